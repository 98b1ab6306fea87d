//! Helpers of the end-to-end tests: the `hotm` binary as a command, the check that it
//! succeeded (printing its stderr when not), and PNG decoding.

use std::path::Path;
use std::process::{Command, Output};

/// The `hotm` binary built for these tests.
pub fn hotm() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hotm"))
}

/// Assert that a run of `hotm` exited 0; its stderr is the failure message.
pub fn assert_success(out: &Output) {
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Decode an RGB PNG: width, height and the pixels (3 bytes each, row by row).
pub fn decode_png(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut pixels = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut pixels).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    pixels.truncate(info.buffer_size());
    (info.width, info.height, pixels)
}

/// [`decode_png`] of a file.
pub fn decode_png_file(path: &Path) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    decode_png(&bytes)
}
