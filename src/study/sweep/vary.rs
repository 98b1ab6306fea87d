//! One `--vary NAME=LO..HI:N` read from the command line, its bounds still text.

use super::error::{vary_error, SweepError};

/// One `--vary NAME=LO..HI:N` as written: the bounds are still text (units are read by the
/// front end).
#[derive(Clone, Debug, PartialEq)]
pub struct VarySpec {
    pub name: String,
    pub lo: String,
    pub hi: String,
    pub count: usize,
}

/// Parse `NAME=LO..HI:N` (values may be quoted: `power="100 W".."300 W":5`).
pub fn parse_vary(text: &str) -> Result<VarySpec, SweepError> {
    let example = "write `--vary NAME=LO..HI:N`, e.g. `--vary power=100W..300W:5`";
    let Some((name, rest)) = text.split_once('=') else {
        return Err(vary_error(
            format!("`--vary {text}`: expected NAME=LO..HI:N"),
            example,
        ));
    };
    let name = name.trim();
    if name.is_empty() {
        return Err(vary_error(format!("`--vary {text}`: no name"), example));
    }
    let Some((range, count)) = rest.rsplit_once(':') else {
        return Err(vary_error(
            format!("`--vary {text}`: missing the number of values `:N`"),
            example,
        ));
    };
    let count: usize = count.trim().parse().map_err(|_| {
        vary_error(
            format!(
                "`--vary {text}`: `{}` is not a number of values",
                count.trim()
            ),
            "N is a whole number of at least 1, e.g. `:5`",
        )
    })?;
    if count == 0 {
        return Err(vary_error(
            format!("`--vary {text}`: N = 0 gives no values"),
            "N is the number of values from LO to HI inclusive: at least 2 for a range, 1 for LO..LO",
        ));
    }
    let Some((lo, hi)) = range.split_once("..") else {
        return Err(vary_error(
            format!("`--vary {text}`: expected a range LO..HI before `:{count}`"),
            example,
        ));
    };
    let unquote = |s: &str| {
        let s = s.trim();
        s.strip_prefix('"')
            .and_then(|v| v.strip_suffix('"'))
            .unwrap_or(s)
            .to_string()
    };
    let (lo, hi) = (unquote(lo), unquote(hi));
    if lo.is_empty() || hi.is_empty() {
        return Err(vary_error(
            format!("`--vary {text}`: a bound of the range is empty"),
            example,
        ));
    }
    Ok(VarySpec {
        name: name.to_string(),
        lo,
        hi,
        count,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_parses_and_refuses() {
        let v = parse_vary("power=100W..300W:5").unwrap();
        assert_eq!(
            (v.name.as_str(), v.lo.as_str(), v.hi.as_str(), v.count),
            ("power", "100W", "300W", 5)
        );
        let v = parse_vary("speed=\"0.2 m/s\"..\"1.6 m/s\":6").unwrap();
        assert_eq!((v.lo.as_str(), v.hi.as_str()), ("0.2 m/s", "1.6 m/s"));
        for bad in [
            "power",
            "=1..2:3",
            "power=100W..300W",
            "power=100W..300W:0",
            "power=100W..300W:x",
            "power=100W:3",
            "power=..300W:3",
        ] {
            assert!(parse_vary(bad).is_err(), "{bad}");
        }
    }
}
