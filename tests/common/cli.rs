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

/// The rows of a study's or a sweep's CSV as maps from column to cell (those CSVs quote only
/// the last, free-text column).
pub fn csv_rows(csv: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|line| {
            let (cells, last) = match line.find(",\"") {
                Some(k) => (&line[..k], line[k + 2..line.len() - 1].to_string()),
                None => {
                    let k = line.rfind(',').unwrap();
                    (&line[..k], line[k + 1..].to_string())
                }
            };
            let mut cells: Vec<String> = cells.split(',').map(String::from).collect();
            cells.push(last);
            assert_eq!(cells.len(), header.len(), "{line}");
            header.iter().map(|h| h.to_string()).zip(cells).collect()
        })
        .collect()
}
