//! VTK XML UnstructuredGrid (`.vtu`) writer for point clouds: material points or nodes as
//! `VTK_VERTEX` cells, with per-point scalar, vector and integer arrays, for ParaView.
//!
//! # Format
//!
//! One `<Piece>` with `NumberOfPoints = NumberOfCells = n`; cell `i` is the vertex at point `i`
//! (connectivity `i`, offset `i + 1`, type 1 = `VTK_VERTEX`), so every point-data array shows
//! in ParaView as points without a glyph filter. Arrays are little-endian binary with a UInt64
//! byte-count header per block (`header_type="UInt64"`, so blocks over 4 GiB are fine).
//! Connectivity and offsets are Int32 when `n + 1` fits in an `i32`, Int64 otherwise.
//!
//! Two encodings ([`VtuEncoding`]):
//! - [`VtuEncoding::AppendedRaw`] (the default): all arrays in one `<AppendedData
//!   encoding="raw">` block after the XML header. The default because it is the smallest (no
//!   4/3 base64 inflation) and the fastest to write (the bytes are copied, not encoded), and
//!   ParaView/VTK read it natively. The file is not well-formed XML (raw bytes
//!   inside an element): that is the VTK convention, and generic XML tools cannot parse it.
//! - [`VtuEncoding::InlineBase64`]: each array base64-encoded inside its `<DataArray>`; a
//!   well-formed XML file, one third larger, for tools that need real XML.
//!
//! # Array names the kernel should use
//!
//! The names in [`names`] carry their units, so a ParaView colour bar is self-describing. The
//! phase convention is [`phase_id`]: `0` solid (T <= solidus), `1` mushy (solidus < T <
//! liquidus), `2` liquid (T >= liquidus), written as UInt8; the liquid fraction, where the
//! kernel has one, is a separate Float64 array in [0, 1]. [`PhaseFlags`] derives the phase, the
//! melt-pool flag (`T > solidus`) and the ever-melted flag (peak `>= liquidus`) from the
//! temperatures, reusing its buffers between snapshots.
//!
//! Non-finite values are written as they are (IEEE bits); the writer does not hide kernel bugs.

use std::fmt::Write as _;
use std::path::Path;

use super::atomic::write_atomic;
use glam::DVec3;

/// Conventional point-data array names (units in the name).
pub mod names {
    /// Temperature, K (Float64).
    pub const TEMPERATURE_K: &str = "temperature_K";
    /// Highest temperature reached so far, K (Float64).
    pub const PEAK_TEMPERATURE_K: &str = "peak_temperature_K";
    /// Phase id, see [`super::phase_id`] (UInt8: 0 solid, 1 mushy, 2 liquid).
    pub const PHASE: &str = "phase";
    /// Liquid volume fraction, 1 (Float64 in [0, 1]).
    pub const LIQUID_FRACTION: &str = "liquid_fraction";
    /// 1 where the point is inside the melt pool now (T above the solidus), else 0 (UInt8).
    pub const MELT_POOL: &str = "melt_pool";
    /// 1 where the point has ever melted (peak temperature above the liquidus), else 0 (UInt8).
    pub const EVER_MELTED: &str = "ever_melted";
    /// Displacement from the reference position, m (Float64 x 3).
    pub const DISPLACEMENT_M: &str = "displacement_m";
    /// Velocity, m/s (Float64 x 3).
    pub const VELOCITY_M_PER_S: &str = "velocity_m_per_s";
    /// von Mises equivalent stress sqrt(3/2 s:s) of the Cauchy stress, Pa (Float64).
    pub const VON_MISES_PA: &str = "von_mises_stress_Pa";
    /// Pressure -tr(sigma)/3, Pa, positive in compression (Float64).
    pub const PRESSURE_PA: &str = "pressure_Pa";
    /// Young's modulus of the phase blend, Pa, zero in the melt (Float64).
    pub const YOUNG_PA: &str = "young_modulus_Pa";
    /// Equivalent plastic strain of the solid (J2 plasticity), 1 (Float64; 0 without a yield
    /// stress, reset by melting).
    pub const PLASTIC_STRAIN: &str = "plastic_strain";
    /// Recoil pressure of the evaporating surface, `0.54 p_sat(T)`, Pa, absolute, 0 where the
    /// surface is not liquid (Float64, top-face surface points).
    pub const RECOIL_PRESSURE_PA: &str = "recoil_pressure_Pa";
}

/// Phase id of a temperature: 0 solid (`T <= solidus`), 1 mushy (`solidus < T < liquidus`),
/// 2 liquid (`T >= liquidus`). Temperatures in K. A NaN temperature maps to 0 (solid).
pub fn phase_id(temperature_k: f64, solidus_k: f64, liquidus_k: f64) -> u8 {
    if temperature_k >= liquidus_k {
        2
    } else if temperature_k > solidus_k {
        1
    } else {
        0
    }
}

/// Phase and melt-pool flag arrays derived from temperatures, for a snapshot; the buffers are
/// kept between snapshots so a run allocates them once.
#[derive(Clone, Debug, Default)]
pub struct PhaseFlags {
    /// [`phase_id`] per point (0 solid, 1 mushy, 2 liquid).
    pub phase: Vec<u8>,
    /// 1 where `T > solidus` (inside the melt pool now), else 0.
    pub melt_pool: Vec<u8>,
    /// 1 where the peak temperature has reached the liquidus, else 0.
    pub ever_melted: Vec<u8>,
}

impl PhaseFlags {
    /// Recompute the flags from per-point temperature and peak temperature (K).
    pub fn update(
        &mut self,
        temperature_k: &[f64],
        peak_temperature_k: &[f64],
        solidus_k: f64,
        liquidus_k: f64,
    ) -> Result<(), VtuError> {
        if peak_temperature_k.len() != temperature_k.len() {
            return Err(VtuError::LengthMismatch {
                name: names::PEAK_TEMPERATURE_K.to_string(),
                expected: temperature_k.len(),
                found: peak_temperature_k.len(),
            });
        }
        self.phase.clear();
        self.phase.extend(
            temperature_k
                .iter()
                .map(|t| phase_id(*t, solidus_k, liquidus_k)),
        );
        self.melt_pool.clear();
        self.melt_pool
            .extend(temperature_k.iter().map(|t| u8::from(*t > solidus_k)));
        self.ever_melted.clear();
        self.ever_melted.extend(
            peak_temperature_k
                .iter()
                .map(|t| u8::from(*t >= liquidus_k)),
        );
        Ok(())
    }

    /// The three flag arrays under their conventional names, ready for [`VtuPiece::uint8s`].
    pub fn named(&self) -> [(&'static str, &[u8]); 3] {
        [
            (names::PHASE, self.phase.as_slice()),
            (names::MELT_POOL, self.melt_pool.as_slice()),
            (names::EVER_MELTED, self.ever_melted.as_slice()),
        ]
    }
}

/// How array data is stored in the file; see the module docs for why raw appended is the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum VtuEncoding {
    /// One raw binary `<AppendedData>` block after the XML (smallest, fastest).
    #[default]
    AppendedRaw,
    /// Base64 inside each `<DataArray>` (well-formed XML).
    InlineBase64,
}

/// One point cloud to write: positions and per-point arrays, all borrowed.
#[derive(Clone, Copy, Debug, Default)]
pub struct VtuPiece<'a> {
    /// Point positions, m.
    pub points: &'a [DVec3],
    /// Float64 scalar arrays `(name, values)`, one value per point.
    pub scalars: &'a [(&'a str, &'a [f64])],
    /// Float64 3-vector arrays `(name, values)`, one vector per point.
    pub vectors: &'a [(&'a str, &'a [DVec3])],
    /// Int32 scalar arrays `(name, values)`, one value per point (ids, counters).
    pub int32s: &'a [(&'a str, &'a [i32])],
    /// UInt8 scalar arrays `(name, values)`, one value per point (flags, phase ids).
    pub uint8s: &'a [(&'a str, &'a [u8])],
    /// Simulation time of the snapshot, s, written as the `TimeValue` field ParaView shows.
    pub time_s: Option<f64>,
}

/// Why a piece cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum VtuError {
    #[error("array `{name}` has {found} values but the piece has {expected} points")]
    LengthMismatch {
        name: String,
        expected: usize,
        found: usize,
    },
    #[error("array name `{name}` is empty, repeated or contains a character other than letters, digits, `_`, `-`, `.`")]
    BadName { name: String },
    #[error("snapshot time {time_s} s is not finite")]
    BadTime { time_s: f64 },
    #[error("cannot write {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
}

/// Write `piece` to `path` atomically with the default encoding (raw appended).
pub fn write_vtu(path: &Path, piece: &VtuPiece) -> Result<(), VtuError> {
    write_vtu_with(path, piece, VtuEncoding::default())
}

/// Write `piece` to `path` atomically with the given encoding.
pub fn write_vtu_with(
    path: &Path,
    piece: &VtuPiece,
    encoding: VtuEncoding,
) -> Result<(), VtuError> {
    let bytes = vtu_bytes(piece, encoding)?;
    write_atomic(path, &bytes).map_err(|source| VtuError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The whole `.vtu` file for `piece`, in memory.
pub fn vtu_bytes(piece: &VtuPiece, encoding: VtuEncoding) -> Result<Vec<u8>, VtuError> {
    check_piece(piece)?;
    // Int32 connectivity/offsets when the largest offset (n) fits, to halve their size.
    let use_int32_cells = i32::try_from(piece.points.len()).is_ok();
    Ok(encode(piece, encoding, use_int32_cells))
}

/// The file bytes of a checked piece, with Int32 or Int64 cell indices.
fn encode(piece: &VtuPiece, encoding: VtuEncoding, use_int32_cells: bool) -> Vec<u8> {
    let n_points = piece.points.len();
    let index_type = if use_int32_cells { "Int32" } else { "Int64" };

    // Every array in file order, with where its bytes come from.
    let mut arrays: Vec<Array> = Vec::new();
    for (name, values) in piece.scalars {
        arrays.push(Array::point_data(
            name,
            "Float64",
            1,
            Payload::Float64(values),
        ));
    }
    for (name, values) in piece.vectors {
        arrays.push(Array::point_data(
            name,
            "Float64",
            3,
            Payload::Vectors(values),
        ));
    }
    for (name, values) in piece.int32s {
        arrays.push(Array::point_data(name, "Int32", 1, Payload::Int32(values)));
    }
    for (name, values) in piece.uint8s {
        arrays.push(Array::point_data(name, "UInt8", 1, Payload::UInt8(values)));
    }
    arrays.push(Array::new(
        Section::Points,
        None,
        "Float64",
        3,
        Payload::Vectors(piece.points),
    ));
    let cell_indices = |first| Payload::CellIndices {
        first,
        n_points,
        use_int32_cells,
    };
    // Cell i is the vertex at point i: connectivity i, end offset i + 1, type VTK_VERTEX.
    arrays.push(Array::new(
        Section::Cells,
        Some("connectivity"),
        index_type,
        1,
        cell_indices(0),
    ));
    arrays.push(Array::new(
        Section::Cells,
        Some("offsets"),
        index_type,
        1,
        cell_indices(1),
    ));
    arrays.push(Array::new(
        Section::Cells,
        Some("types"),
        "UInt8",
        1,
        Payload::VertexTypes(n_points),
    ));

    let payload_total: usize = arrays.iter().map(|a| 8 + a.payload.n_bytes()).sum();
    let capacity = match encoding {
        VtuEncoding::AppendedRaw => payload_total + 4096,
        VtuEncoding::InlineBase64 => payload_total / 3 * 4 + 64 * arrays.len() + 4096,
    };
    let mut out: Vec<u8> = Vec::with_capacity(capacity);

    let mut head = String::with_capacity(4096);
    head.push_str("<?xml version=\"1.0\"?>\n");
    head.push_str(
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
    );
    if let Some(time_s) = piece.time_s {
        // Shortest round-trip decimal form of the time; ascii so a reader needs no decoding.
        let _ = write!(
            head,
            "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" \
             NumberOfTuples=\"1\" format=\"ascii\">{time_s:e}</DataArray>\n    </FieldData>\n"
        );
    }
    let _ = writeln!(
        head,
        "    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_points}\">"
    );

    // Offset of each array's block in the appended section, relative to the byte after `_`.
    let mut appended_offset = 0usize;
    let mut array_idx = 0;
    for section in [Section::PointData, Section::Points, Section::Cells] {
        match section {
            Section::PointData => {
                head.push_str("      <PointData");
                if let Some((name, _)) = piece.scalars.first() {
                    let _ = write!(head, " Scalars=\"{name}\"");
                }
                if let Some((name, _)) = piece.vectors.first() {
                    let _ = write!(head, " Vectors=\"{name}\"");
                }
                head.push_str(">\n");
            }
            Section::Points => head.push_str("      <Points>\n"),
            Section::Cells => head.push_str("      <Cells>\n"),
        }
        while array_idx < arrays.len() && arrays[array_idx].section == section {
            let array = &arrays[array_idx];
            let _ = write!(head, "        <DataArray type=\"{}\"", array.vtk_type);
            if let Some(name) = array.name {
                let _ = write!(head, " Name=\"{name}\"");
            }
            if array.n_components > 1 {
                let _ = write!(head, " NumberOfComponents=\"{}\"", array.n_components);
            }
            match encoding {
                VtuEncoding::AppendedRaw => {
                    let _ = writeln!(head, " format=\"appended\" offset=\"{appended_offset}\"/>");
                    appended_offset += 8 + array.payload.n_bytes();
                }
                VtuEncoding::InlineBase64 => {
                    // Header and data are one base64 stream, as VTK writes and reads them.
                    head.push_str(" format=\"binary\">");
                    out.extend_from_slice(head.as_bytes());
                    head.clear();
                    let mut raw = Vec::with_capacity(8 + array.payload.n_bytes());
                    array.payload.write_block(&mut raw);
                    encode_base64_into(&raw, &mut out);
                    head.push_str("</DataArray>\n");
                }
            }
            array_idx += 1;
        }
        match section {
            Section::PointData => head.push_str("      </PointData>\n"),
            Section::Points => head.push_str("      </Points>\n"),
            Section::Cells => head.push_str("      </Cells>\n"),
        }
    }
    head.push_str("    </Piece>\n  </UnstructuredGrid>\n");
    out.extend_from_slice(head.as_bytes());
    if encoding == VtuEncoding::AppendedRaw {
        out.extend_from_slice(b"  <AppendedData encoding=\"raw\">\n   _");
        for array in &arrays {
            array.payload.write_block(&mut out);
        }
        out.extend_from_slice(b"\n  </AppendedData>\n");
    }
    out.extend_from_slice(b"</VTKFile>\n");
    out
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Section {
    PointData,
    Points,
    Cells,
}

/// One `<DataArray>`: where it goes, how VTK reads it, where its bytes come from.
struct Array<'a> {
    section: Section,
    /// `Name` attribute; the `Points` array has none.
    name: Option<&'a str>,
    vtk_type: &'static str,
    n_components: usize,
    payload: Payload<'a>,
}

impl<'a> Array<'a> {
    fn new(
        section: Section,
        name: Option<&'a str>,
        vtk_type: &'static str,
        n_components: usize,
        payload: Payload<'a>,
    ) -> Self {
        Array {
            section,
            name,
            vtk_type,
            n_components,
            payload,
        }
    }

    fn point_data(
        name: &'a str,
        vtk_type: &'static str,
        n_components: usize,
        payload: Payload<'a>,
    ) -> Self {
        Array::new(
            Section::PointData,
            Some(name),
            vtk_type,
            n_components,
            payload,
        )
    }
}

/// The source of an array's bytes, all little-endian.
enum Payload<'a> {
    Float64(&'a [f64]),
    /// 3-vectors as their x, y, z Float64 components, point after point.
    Vectors(&'a [DVec3]),
    Int32(&'a [i32]),
    UInt8(&'a [u8]),
    /// `first, first + 1, ...`, `n_points` values: connectivity (first 0) or offsets (first 1).
    CellIndices {
        first: usize,
        n_points: usize,
        use_int32_cells: bool,
    },
    /// `n_points` copies of `VTK_VERTEX` (1).
    VertexTypes(usize),
}

impl Payload<'_> {
    fn n_bytes(&self) -> usize {
        match self {
            Payload::Float64(values) => 8 * values.len(),
            Payload::Vectors(values) => 24 * values.len(),
            Payload::Int32(values) => 4 * values.len(),
            Payload::UInt8(values) => values.len(),
            Payload::CellIndices {
                n_points,
                use_int32_cells,
                ..
            } => n_points * if *use_int32_cells { 4 } else { 8 },
            Payload::VertexTypes(n_points) => *n_points,
        }
    }

    /// Append the block: the UInt64 byte count, then the bytes.
    fn write_block(&self, out: &mut Vec<u8>) {
        out.extend_from_slice(&(self.n_bytes() as u64).to_le_bytes());
        match self {
            Payload::Float64(values) => extend_f64(out, values),
            Payload::Vectors(values) => {
                out.reserve(24 * values.len());
                for value in *values {
                    extend_f64(out, &value.to_array());
                }
            }
            Payload::Int32(values) => {
                for value in *values {
                    out.extend_from_slice(&value.to_le_bytes());
                }
            }
            Payload::UInt8(values) => out.extend_from_slice(values),
            Payload::CellIndices {
                first,
                n_points,
                use_int32_cells,
            } => {
                let indices = *first..first + n_points;
                if *use_int32_cells {
                    indices.for_each(|index| out.extend_from_slice(&(index as i32).to_le_bytes()));
                } else {
                    indices.for_each(|index| out.extend_from_slice(&(index as i64).to_le_bytes()));
                }
            }
            Payload::VertexTypes(n_points) => {
                const VTK_VERTEX: u8 = 1;
                out.resize(out.len() + n_points, VTK_VERTEX);
            }
        }
    }
}

fn extend_f64(out: &mut Vec<u8>, values: &[f64]) {
    out.reserve(8 * values.len());
    for value in values {
        out.extend_from_slice(&value.to_le_bytes());
    }
}

fn check_piece(piece: &VtuPiece) -> Result<(), VtuError> {
    let n_points = piece.points.len();
    if let Some(time_s) = piece.time_s {
        if !time_s.is_finite() {
            return Err(VtuError::BadTime { time_s });
        }
    }
    let mut seen: Vec<&str> = Vec::new();
    let named_lengths = piece
        .scalars
        .iter()
        .map(|(n, v)| (*n, v.len()))
        .chain(piece.vectors.iter().map(|(n, v)| (*n, v.len())))
        .chain(piece.int32s.iter().map(|(n, v)| (*n, v.len())))
        .chain(piece.uint8s.iter().map(|(n, v)| (*n, v.len())));
    for (name, length) in named_lengths {
        // Names go into XML attributes unescaped, so only a safe alphabet is accepted.
        let safe = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
        if !safe || seen.contains(&name) {
            return Err(VtuError::BadName {
                name: name.to_string(),
            });
        }
        seen.push(name);
        if length != n_points {
            return Err(VtuError::LengthMismatch {
                name: name.to_string(),
                expected: n_points,
                found: length,
            });
        }
    }
    Ok(())
}

/// Standard base64 (RFC 4648, with `=` padding) of `bytes`, appended to `out`.
fn encode_base64_into(bytes: &[u8], out: &mut Vec<u8>) {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    out.reserve(bytes.len().div_ceil(3) * 4);
    let mut chunks = bytes.chunks_exact(3);
    for chunk in chunks.by_ref() {
        let triple = (chunk[0] as u32) << 16 | (chunk[1] as u32) << 8 | chunk[2] as u32;
        out.extend_from_slice(&[
            ALPHABET[(triple >> 18) as usize & 63],
            ALPHABET[(triple >> 12) as usize & 63],
            ALPHABET[(triple >> 6) as usize & 63],
            ALPHABET[triple as usize & 63],
        ]);
    }
    let rest = chunks.remainder();
    match rest.len() {
        1 => {
            let triple = (rest[0] as u32) << 16;
            out.extend_from_slice(&[
                ALPHABET[(triple >> 18) as usize & 63],
                ALPHABET[(triple >> 12) as usize & 63],
                b'=',
                b'=',
            ]);
        }
        2 => {
            let triple = (rest[0] as u32) << 16 | (rest[1] as u32) << 8;
            out.extend_from_slice(&[
                ALPHABET[(triple >> 18) as usize & 63],
                ALPHABET[(triple >> 12) as usize & 63],
                ALPHABET[(triple >> 6) as usize & 63],
                b'=',
            ]);
        }
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_test_vectors() {
        // RFC 4648 section 10.
        let cases = [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ];
        for (plain, encoded) in cases {
            let mut out = Vec::new();
            encode_base64_into(plain.as_bytes(), &mut out);
            assert_eq!(String::from_utf8(out).unwrap(), encoded, "input {plain:?}");
        }
    }

    #[test]
    fn int64_cell_indices_hold_the_same_cells() {
        // The Int64 path is taken only past 2^31 points; force it on a small piece.
        let points = [
            DVec3::new(1.0, 2.0, 3.0),
            DVec3::new(4.0, 5.0, 6.0),
            DVec3::new(7.0, 8.0, 9.0),
        ];
        let piece = VtuPiece {
            points: &points,
            ..Default::default()
        };
        let narrow = encode(&piece, VtuEncoding::AppendedRaw, true);
        let wide = encode(&piece, VtuEncoding::AppendedRaw, false);
        let text = String::from_utf8_lossy(&wide);
        assert!(text.contains("type=\"Int64\" Name=\"connectivity\""));
        assert!(text.contains("type=\"Int64\" Name=\"offsets\""));
        assert_eq!(wide.len() - narrow.len(), 2 * 4 * points.len());
        // Appended blocks: Points (8 + 72), connectivity (8 + 24), offsets (8 + 24), types.
        let marker = b"<AppendedData encoding=\"raw\">\n   _";
        let data_start = wide
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap()
            + marker.len();
        let block = |offset: usize| {
            let start = data_start + offset;
            let n_bytes = u64::from_le_bytes(wide[start..start + 8].try_into().unwrap()) as usize;
            wide[start + 8..start + 8 + n_bytes]
                .chunks_exact(8)
                .map(|c| i64::from_le_bytes(c.try_into().unwrap()))
                .collect::<Vec<_>>()
        };
        assert_eq!(block(80), [0, 1, 2]);
        assert_eq!(block(80 + 32), [1, 2, 3]);
    }

    #[test]
    fn phase_flags_follow_temperature_and_peak() {
        let mut flags = PhaseFlags::default();
        let temperature = [300.0, 1600.0, 1700.0, 1500.0];
        let peak = [300.0, 1600.0, 1700.0, 1650.0];
        flags.update(&temperature, &peak, 1533.0, 1650.0).unwrap();
        assert_eq!(flags.phase, [0, 1, 2, 0]);
        assert_eq!(flags.melt_pool, [0, 1, 1, 0]);
        assert_eq!(flags.ever_melted, [0, 0, 1, 1]);
        assert_eq!(flags.named()[1].0, names::MELT_POOL);
        assert!(flags
            .update(&temperature, &peak[..3], 1533.0, 1650.0)
            .is_err());
    }

    #[test]
    fn phase_ids_follow_the_documented_convention() {
        assert_eq!(phase_id(1000.0, 1533.0, 1609.0), 0);
        assert_eq!(phase_id(1533.0, 1533.0, 1609.0), 0);
        assert_eq!(phase_id(1600.0, 1533.0, 1609.0), 1);
        assert_eq!(phase_id(1609.0, 1533.0, 1609.0), 2);
        assert_eq!(phase_id(f64::NAN, 1533.0, 1609.0), 0);
    }
}
