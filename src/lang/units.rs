//! Dimensions and quantities: every number of a recipe is converted to SI on reading and
//! carries its dimension, so a length where a power belongs is caught before anything runs.
//!
//! Dimensions are exponents of (metre, kilogram, second, kelvin, radian, mole). The radian is kept
//! as a dimension of its own so that `angle = 45` (no unit) or `angle = 45 mm` is an error;
//! `deg` converts to radians. `degC` is an absolute temperature (K = degC + 273.15) and is
//! accepted only as the whole unit of a number, never inside a compound unit.

/// Exponents of (m, kg, s, K, rad, mol).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim(pub [i8; 6]);

impl Dim {
    pub const NONE: Dim = Dim([0, 0, 0, 0, 0, 0]);
    pub const LENGTH: Dim = Dim([1, 0, 0, 0, 0, 0]);
    pub const MASS: Dim = Dim([0, 1, 0, 0, 0, 0]);
    pub const TIME: Dim = Dim([0, 0, 1, 0, 0, 0]);
    pub const TEMPERATURE: Dim = Dim([0, 0, 0, 1, 0, 0]);
    pub const ANGLE: Dim = Dim([0, 0, 0, 0, 1, 0]);
    pub const POWER: Dim = Dim([2, 1, -3, 0, 0, 0]);
    pub const ENERGY: Dim = Dim([2, 1, -2, 0, 0, 0]);
    pub const FORCE: Dim = Dim([1, 1, -2, 0, 0, 0]);
    pub const PRESSURE: Dim = Dim([-1, 1, -2, 0, 0, 0]);
    pub const SPEED: Dim = Dim([1, 0, -1, 0, 0, 0]);
    pub const DENSITY: Dim = Dim([-3, 1, 0, 0, 0, 0]);
    pub const CONDUCTIVITY: Dim = Dim([1, 1, -3, -1, 0, 0]);
    pub const HEAT_CAPACITY: Dim = Dim([2, 0, -2, -1, 0, 0]);
    pub const SPECIFIC_ENERGY: Dim = Dim([2, 0, -2, 0, 0, 0]);
    pub const EXPANSION: Dim = Dim([0, 0, 0, -1, 0, 0]);
    pub const VISCOSITY: Dim = Dim([-1, 1, -1, 0, 0, 0]);
    pub const HEAT_TRANSFER: Dim = Dim([0, 1, -3, -1, 0, 0]);
    pub const AMOUNT: Dim = Dim([0, 0, 0, 0, 0, 1]);
    pub const MOLAR_MASS: Dim = Dim([0, 1, 0, 0, 0, -1]);

    pub fn times(self, other: Dim) -> Dim {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o = o.saturating_add(b);
        }
        Dim(out)
    }

    pub fn per(self, other: Dim) -> Dim {
        let mut out = self.0;
        for (o, b) in out.iter_mut().zip(other.0) {
            *o = o.saturating_sub(b);
        }
        Dim(out)
    }

    pub fn pow(self, power: i8) -> Dim {
        let mut out = self.0;
        for o in out.iter_mut() {
            *o = o.saturating_mul(power);
        }
        Dim(out)
    }

    /// The SI unit of this dimension, e.g. `W/(m K)`, or exponent form for unnamed ones.
    pub fn si_unit(self) -> String {
        if let Some((_, unit)) = NAMED.iter().find(|(d, _)| d.0 == self) {
            return unit.to_string();
        }
        let names = ["m", "kg", "s", "K", "rad", "mol"];
        let mut parts = Vec::new();
        for (name, &e) in names.iter().zip(self.0.iter()) {
            match e {
                0 => {}
                1 => parts.push(name.to_string()),
                _ => parts.push(format!("{name}^{e}")),
            }
        }
        if parts.is_empty() {
            "no unit".to_string()
        } else {
            parts.join(" ")
        }
    }

    /// A phrase naming the dimension: `a length (m)`, `a power (W)`, `a number without unit`.
    pub fn describe(self) -> String {
        if self == Dim::NONE {
            return "a number without unit".to_string();
        }
        match NAMED.iter().find(|(d, _)| d.0 == self) {
            Some(((_, name), unit)) => format!("{name} ({unit})"),
            None => format!("a quantity in {}", self.si_unit()),
        }
    }
}

/// Dimensions with a name, for messages.
const NAMED: &[((Dim, &str), &str)] = &[
    ((Dim::LENGTH, "a length"), "m"),
    ((Dim::MASS, "a mass"), "kg"),
    ((Dim::TIME, "a time"), "s"),
    ((Dim::TEMPERATURE, "a temperature"), "K"),
    ((Dim::ANGLE, "an angle"), "rad"),
    ((Dim::AMOUNT, "an amount of substance"), "mol"),
    ((Dim::MOLAR_MASS, "a molar mass"), "kg/mol"),
    ((Dim::POWER, "a power"), "W"),
    ((Dim::ENERGY, "an energy"), "J"),
    ((Dim::FORCE, "a force"), "N"),
    ((Dim::PRESSURE, "a pressure"), "Pa"),
    ((Dim::SPEED, "a speed"), "m/s"),
    ((Dim::DENSITY, "a density"), "kg/m^3"),
    ((Dim::CONDUCTIVITY, "a thermal conductivity"), "W/(m K)"),
    ((Dim::HEAT_CAPACITY, "a specific heat capacity"), "J/(kg K)"),
    ((Dim::SPECIFIC_ENERGY, "a specific energy"), "J/kg"),
    ((Dim::EXPANSION, "an expansion coefficient"), "1/K"),
    ((Dim::VISCOSITY, "a viscosity"), "Pa s"),
    (
        (Dim::HEAT_TRANSFER, "a heat transfer coefficient"),
        "W/(m^2 K)",
    ),
    ((Dim([2, 0, 0, 0, 0, 0]), "an area"), "m^2"),
    ((Dim([3, 0, 0, 0, 0, 0]), "a volume"), "m^3"),
    ((Dim([0, 0, -1, 0, 0, 0]), "a frequency"), "1/s"),
    ((Dim([0, 0, -1, 1, 0, 0]), "a heating rate"), "K/s"),
];

/// A number in SI units with its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quantity {
    pub value: f64,
    pub dim: Dim,
}

impl Quantity {
    pub fn new(value: f64, dim: Dim) -> Self {
        Quantity { value, dim }
    }

    pub fn number(value: f64) -> Self {
        Quantity {
            value,
            dim: Dim::NONE,
        }
    }
}

/// What a unit name means: SI value = number * scale (+ offset for degC), and its dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnitInfo {
    pub scale: f64,
    pub dim: Dim,
    /// Only `degC`: an absolute temperature with an offset.
    pub is_celsius: bool,
}

/// Units that take no prefix, with their scale to SI.
const PLAIN_UNITS: &[(&str, f64, Dim)] = &[
    ("K", 1.0, Dim::TEMPERATURE),
    ("deg", std::f64::consts::PI / 180.0, Dim::ANGLE),
    ("rad", 1.0, Dim::ANGLE),
    ("Hz", 1.0, Dim([0, 0, -1, 0, 0, 0])),
    ("kHz", 1e3, Dim([0, 0, -1, 0, 0, 0])),
    ("min", 60.0, Dim::TIME),
    ("h", 3600.0, Dim::TIME),
    ("%", 0.01, Dim::NONE),
];

/// Units that take the prefixes n u µ m c k M G.
const PREFIXABLE: &[(&str, f64, Dim)] = &[
    ("m", 1.0, Dim::LENGTH),
    ("s", 1.0, Dim::TIME),
    ("g", 1e-3, Dim::MASS),
    ("W", 1.0, Dim::POWER),
    ("J", 1.0, Dim::ENERGY),
    ("Pa", 1.0, Dim::PRESSURE),
    ("N", 1.0, Dim::FORCE),
    ("mol", 1.0, Dim::AMOUNT),
];

const PREFIXES: &[(&str, f64)] = &[
    ("n", 1e-9),
    ("u", 1e-6),
    ("µ", 1e-6),
    ("μ", 1e-6),
    ("m", 1e-3),
    ("c", 1e-2),
    ("k", 1e3),
    ("M", 1e6),
    ("G", 1e9),
];

/// Look a unit name up.
pub fn lookup(name: &str) -> Option<UnitInfo> {
    if name == "degC" {
        return Some(UnitInfo {
            scale: 1.0,
            dim: Dim::TEMPERATURE,
            is_celsius: true,
        });
    }
    for &(unit, scale, dim) in PLAIN_UNITS.iter().chain(PREFIXABLE) {
        if unit == name {
            return Some(UnitInfo {
                scale,
                dim,
                is_celsius: false,
            });
        }
    }
    for &(prefix, prefix_scale) in PREFIXES {
        if let Some(rest) = name.strip_prefix(prefix) {
            for &(unit, scale, dim) in PREFIXABLE {
                if unit == rest {
                    return Some(UnitInfo {
                        scale: prefix_scale * scale,
                        dim,
                        is_celsius: false,
                    });
                }
            }
        }
    }
    None
}

/// Every spelling `lookup` accepts (for did-you-mean).
pub fn all_unit_names() -> Vec<String> {
    let mut names: Vec<String> = vec!["degC".to_string()];
    names.extend(PLAIN_UNITS.iter().map(|u| u.0.to_string()));
    names.extend(PREFIXABLE.iter().map(|u| u.0.to_string()));
    for (prefix, _) in PREFIXES.iter().filter(|p| p.0 != "μ") {
        for (unit, _, _) in PREFIXABLE {
            names.push(format!("{prefix}{unit}"));
        }
    }
    names
}

/// What a unit name means in words (`MW`: megawatt), for messages; None for unknown names.
pub fn unit_meaning(name: &str) -> Option<String> {
    const WORDS: &[(&str, &str)] = &[
        ("m", "metre"),
        ("s", "second"),
        ("g", "gram"),
        ("W", "watt"),
        ("J", "joule"),
        ("Pa", "pascal"),
        ("N", "newton"),
        ("K", "kelvin"),
        ("deg", "degree of angle"),
        ("rad", "radian"),
        ("Hz", "hertz"),
        ("kHz", "kilohertz"),
        ("min", "minute"),
        ("h", "hour"),
        ("%", "percent"),
        ("degC", "degree Celsius"),
    ];
    const PREFIX_WORDS: &[(&str, &str)] = &[
        ("n", "nano"),
        ("u", "micro"),
        ("µ", "micro"),
        ("μ", "micro"),
        ("m", "milli"),
        ("c", "centi"),
        ("k", "kilo"),
        ("M", "mega"),
        ("G", "giga"),
    ];
    lookup(name)?;
    if let Some((_, word)) = WORDS.iter().find(|(unit, _)| *unit == name) {
        return Some(word.to_string());
    }
    PREFIX_WORDS.iter().find_map(|(prefix, prefix_word)| {
        let rest = name.strip_prefix(prefix)?;
        let (_, word) = WORDS.iter().find(|(unit, _)| *unit == rest)?;
        Some(format!("{prefix_word}{word}"))
    })
}

/// The units whose names differ from `name` only in case, with their meaning:
/// `Mw` -> `MW` (megawatt), `mW` (milliwatt).
pub fn case_variants(name: &str) -> Vec<(String, String)> {
    let mut names = all_unit_names();
    names.sort();
    names.dedup();
    names
        .into_iter()
        .filter(|n| n != name && n.to_lowercase() == name.to_lowercase())
        .filter_map(|n| unit_meaning(&n).map(|m| (n, m)))
        .collect()
}

/// Common unit mistakes with a direct fix.
pub fn unit_hint(name: &str) -> Option<&'static str> {
    match name {
        "C" | "degc" | "celsius" | "°C" => {
            Some("write `degC` for degrees Celsius (converted to K)")
        }
        "micron" | "microns" | "mu" => Some("write `um` (or `µm`) for micrometres"),
        "sec" | "secs" => Some("write `s` for seconds"),
        "kelvin" | "k" => Some("write `K` for kelvin"),
        "w" | "watt" | "watts" => Some("write `W` for watts"),
        "degree" | "degrees" => Some("write `deg` for degrees of angle"),
        // `format = 3dthesis` reads as the number 3 in a unit `dthesis`.
        "dthesis" | "DThesis" => {
            Some("the 3DThesis scan file format is written `format = thesis3d` (a word cannot start with a digit)")
        }
        _ => None,
    }
}

/// Format a quantity in its SI unit, compactly (`8.5e-5 m`).
pub fn format_si(q: Quantity) -> String {
    if q.dim == Dim::NONE {
        format!("{}", q.value)
    } else {
        format!("{} {}", q.value, q.dim.si_unit())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_scale_to_si() {
        assert_eq!(lookup("um").map(|u| u.scale), Some(1e-6));
        assert_eq!(lookup("µm").map(|u| u.scale), Some(1e-6));
        assert_eq!(lookup("GPa").map(|u| u.scale), Some(1e9));
        assert_eq!(
            lookup("kg").map(|u| (u.scale, u.dim)),
            Some((1.0, Dim::MASS))
        );
        assert_eq!(lookup("ms").map(|u| u.scale), Some(1e-3));
        assert_eq!(lookup("min").map(|u| u.scale), Some(60.0));
        assert_eq!(lookup("h").map(|u| u.scale), Some(3600.0));
        assert!(lookup("mK").is_none());
        assert!(lookup("degC").is_some_and(|u| u.is_celsius));
    }

    #[test]
    fn case_variants_name_every_unit_of_another_case() {
        let variants = case_variants("Mw");
        assert_eq!(
            variants,
            [
                ("MW".to_string(), "megawatt".to_string()),
                ("mW".to_string(), "milliwatt".to_string())
            ]
        );
        assert_eq!(unit_meaning("um").as_deref(), Some("micrometre"));
        assert!(case_variants("parsec").is_empty());
    }

    #[test]
    fn dimensions_compose() {
        let w_per_m_k = Dim::POWER.per(Dim::LENGTH.times(Dim::TEMPERATURE));
        assert_eq!(w_per_m_k, Dim::CONDUCTIVITY);
        assert_eq!(
            Dim::CONDUCTIVITY.describe(),
            "a thermal conductivity (W/(m K))"
        );
        assert_eq!(Dim::LENGTH.pow(3).si_unit(), "m^3");
        let g_per_mol = Dim::MASS.per(Dim::AMOUNT);
        assert_eq!(g_per_mol, Dim::MOLAR_MASS);
        assert_eq!(Dim::MOLAR_MASS.describe(), "a molar mass (kg/mol)");
        assert_eq!(
            lookup("mol").map(|u| (u.scale, u.dim)),
            Some((1.0, Dim::AMOUNT))
        );
    }
}
