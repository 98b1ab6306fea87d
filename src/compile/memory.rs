//! Memory limits: the default (80 % of the machine's memory, from /proc/meminfo), sizes as
//! people write them (`16GB`, `800MiB`), and the refusal of a plan whose estimate exceeds the
//! limit. Shared by `hotm plan`, `hotm run` and, through `compile::limits`, `hotm check`.

use crate::diagnostic::{Code, Diagnostic};
use crate::plan::Plan;

/// 80 % of the machine's total memory, bytes; None where /proc/meminfo cannot be read.
pub fn default_limit_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024) / 10 * 8)
}

/// `16GB`, `16 GiB`, `800MB`, `800MiB`, `1e9` (bytes); None for anything else.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    if let Ok(bytes) = t.parse::<f64>() {
        return (bytes.is_finite() && bytes >= 1.0).then_some(bytes as u64);
    }
    let split = t.find(|c: char| c.is_ascii_alphabetic()).unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim() {
        "" | "B" => 1.0,
        "kB" | "KB" => 1e3,
        "MB" => 1e6,
        "GB" => 1e9,
        "TB" => 1e12,
        "KiB" => 1024.0,
        "MiB" => 1024.0 * 1024.0,
        "GiB" => 1024.0f64.powi(3),
        "TiB" => 1024.0f64.powi(4),
        _ => return None,
    };
    let bytes = value * scale;
    (bytes.is_finite() && bytes >= 1.0).then_some(bytes as u64)
}

/// A size in bytes for people: `743.9 MB`.
pub fn format_bytes(n: u64) -> String {
    let x = n as f64;
    if x >= 1e9 {
        format!("{:.2} GB", x / 1e9)
    } else if x >= 1e6 {
        format!("{:.1} MB", x / 1e6)
    } else {
        format!("{:.1} kB", x / 1e3)
    }
}

/// The `amr::memory_limit` error when the plan's estimate exceeds `limit_bytes`.
pub fn check_limit(plan: &Plan, limit_bytes: u64) -> Option<Diagnostic> {
    (plan.estimate.memory_bytes > limit_bytes).then(|| {
        Diagnostic::detached(
            Code::MemoryLimit,
            format!(
                "estimated memory {} exceeds the limit of {}",
                format_bytes(plan.estimate.memory_bytes),
                format_bytes(limit_bytes)
            ),
        )
        .with_help("coarsen `finest`, narrow `refine_within`, or raise `--max-memory`")
        .with_plan_fields(&["resolution.finest_m", "resolution.refine_within_m"])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("16GB"), Some(16_000_000_000));
        assert_eq!(parse_size("1 GiB"), Some(1 << 30));
        assert_eq!(parse_size("800MiB"), Some(800 << 20));
        assert_eq!(parse_size("1e9"), Some(1_000_000_000));
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("-5GB"), None);
    }
}
