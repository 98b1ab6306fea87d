//! No input makes the front end panic. Random token soup, randomly mutated recipes, and
//! recipes broken on purpose go through `hotm::check` (parse, lower, check, compile); every
//! outcome must be a list of diagnostics with valid spans that renders, and a recipe broken on
//! purpose must report an error. 10,000 cases in the default run; `HOTM_FUZZ_CASES=N` runs N
//! per strategy for longer fuzzing (`HOTM_FUZZ_CASES=200000 cargo test --release --test fuzz`).

use hotm::{Checked, MemoryWorld};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

const TRACK: &str = r#"// A track recipe for fuzzing.
use lib/alloy
let power = 150 W
let speed = 0.5 m/s
let hatch = 2 * 50 um
scene s {
  domain { shape = box(4 mm, 4 mm, 1 mm)  material = alloy  temperature = 20 degC }
  resolution { finest = 20 um  coarsest = 320 um  refine_within = 100 um }
  laser { power = power  d4sigma = 100 um  absorptivity = 0.4  profile = top_hat }
  scan = path([line(to = (1 mm, 0 mm), speed = speed), jump(to = (1 mm, 0.2 mm), speed = 2 m/s),
               dwell(time = 10 us), line(to = (-1 mm, 0.2 mm), speed = speed, power = 100 W)],
              start = (-1 mm, 0 mm))
  boundary top { convection = 10 W/(m^2 K)  emissivity = 0.3  ambient = 293 K }
  boundary bottom { temperature = 293 K  mechanics = fixed }
  physics { radiation = off }
  until = 2 * scan_end + 0.1 ms
  step { max_travel = 0.5  max_dT = 100 K }
  output {
    melt_pool()
    cooling_rate(from = 1500 K, to = 1200 K)
    probe(name = "p", at = (0 mm, 0 mm, -10 um))
    fields(every = 0.1 ms, vars = [temperature, displacement])
  }
}
"#;

const MATERIAL: &str = r#"// A material file for fuzzing.
material alloy {
  name = "Alloy"  source = "made up"
  solidus = 1500 K  liquidus = 1600 K  boiling = 3000 K
  latent_heat = 2.5e5 J/kg  latent_heat_vaporization = 6e6 J/kg
  solid {
    density = 8000 kg/m^3   source "a"
    conductivity = table { 300 K: 10 W/(m K), 1500 K: 30 W/(m K) }
    heat_capacity = table { 300 K: 450 J/(kg K), 1500 K: 650 J/(kg K) }
    expansion = 1.3e-5 1/K  young = 200 GPa  poisson = 0.3
  }
  liquid { density = 7500 kg/m^3  conductivity = 30 W/(m K)  heat_capacity = 700 J/(kg K)
           viscosity = 7e-3 Pa s  tait = (7e7 Pa, 7) }
}
scan squares = polyline(points = [(0 mm, 0 mm), (1 mm, 0 mm), (1 mm, 1 mm)], speed = 1 m/s)
scan hatching = island(region = rect(2 mm, 2 mm, center = (0.5 mm, 0 mm)), island = 1 mm,
                       shift = 0.2 mm, order = shuffled, hatch = 80 um, angle = 45 deg,
                       rotate_per_layer = 67 deg, speed = 1 m/s, layers = 2, layer_thickness = 40 um)
"#;

const HATCH: &str = r#"// A hatching recipe for fuzzing (the scan module's strategies run on every mutation).
use lib/alloy
scene h {
  domain { shape = box(min = (-2 mm, 0 mm, -1 mm), max = (2 mm, 2 mm, 0 mm))  material = alloy
           temperature = 293 K  symmetry = y }
  resolution { finest = 40 um  coarsest = 320 um  refine_within = 100 um }
  laser { power = 100 W  radius = 50 um  absorptivity = 0.3 }
  scan = sequence([hatching, stripe(region = rect(1 mm, 1 mm), width = 0.5 mm, overlap = 20 um,
                                    hatch = 100 um, angle = 30 deg, speed = 1 m/s, dwell = 10 us)])
  until = scan_end + 0.1 ms
}
"#;

const SEEDS: &[&str] = &[TRACK, MATERIAL, HATCH];

const TOKENS: &[&str] = &[
    "let",
    "use",
    "material",
    "scene",
    "scan",
    "table",
    "source",
    "domain",
    "laser",
    "resolution",
    "boundary",
    "top",
    "output",
    "physics",
    "until",
    "scan_end",
    "track",
    "box",
    "rect",
    "island",
    "power",
    "speed",
    "in625",
    "testmetal",
    "=",
    "{",
    "}",
    "(",
    ")",
    "[",
    "]",
    ",",
    ":",
    ".",
    "+",
    "-",
    "*",
    "/",
    "^",
    "\"",
    "\"x\"",
    "//",
    "\n",
    " ",
    "  ",
    "\t",
    "1",
    "0",
    "-3",
    "1e5",
    "1e400",
    "2.5",
    "85",
    "um",
    "mm",
    "m",
    "s",
    "K",
    "W",
    "degC",
    "kg/m^3",
    "W/(m K)",
    "1/K",
    "Pa s",
    "µm",
    "%",
    "deg",
    "GPa",
    "@",
    "$",
    "é",
    "🙂",
    "\\",
    "_",
    "x_min",
    "on",
    "off",
    "auto",
];

fn world() -> MemoryWorld {
    MemoryWorld::new()
        .with_stdlib_file(
            "materials/testmetal.amr",
            include_str!("../golden/stdlib/materials/testmetal.amr"),
        )
        .with_file("lib/alloy.amr", MATERIAL)
}

fn cases() -> u32 {
    std::env::var("HOTM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

fn runner(default_cases: u32) -> TestRunner {
    let n = if cases() > 0 { cases() } else { default_cases };
    TestRunner::new(Config {
        cases: n,
        failure_persistence: None,
        ..Config::default()
    })
}

/// Every diagnostic points inside its file at character boundaries, and the report renders.
fn assert_well_formed(checked: &Checked) -> Result<(), TestCaseError> {
    for d in &checked.diagnostics {
        if let Some(label) = &d.primary {
            let text = &checked.sources.get(label.span.file).text;
            prop_assert!(
                label.span.start <= label.span.end && label.span.end <= text.len(),
                "{d:?}"
            );
            prop_assert!(
                text.is_char_boundary(label.span.start) && text.is_char_boundary(label.span.end)
            );
            prop_assert!(!d.message.is_empty());
        }
    }
    if !checked.diagnostics.is_empty() {
        prop_assert!(!checked.render(false).is_empty());
    }
    Ok(())
}

fn check(text: &str) -> Checked {
    hotm::check_text(&world(), "fuzz.amr", text)
}

#[test]
fn random_token_soup_never_panics() {
    let strategy = proptest::collection::vec(0..TOKENS.len(), 0..120).prop_map(|picks| {
        picks
            .into_iter()
            .map(|i| TOKENS[i])
            .collect::<Vec<_>>()
            .join(" ")
    });
    runner(4000)
        .run(&strategy, |text| {
            let checked = check(&text);
            assert_well_formed(&checked)
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn random_bytes_never_panic() {
    runner(1000)
        .run(&proptest::collection::vec(any::<u8>(), 0..400), |bytes| {
            let text = String::from_utf8_lossy(&bytes).to_string();
            let checked = check(&text);
            assert_well_formed(&checked)
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

#[derive(Clone, Debug)]
enum Mutation {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: usize },
    Duplicate { at: usize, len: usize },
    Replace { at: usize, token: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 1..40usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Insert { at, token }),
        (any::<usize>(), 1..80usize).prop_map(|(at, len)| Mutation::Duplicate { at, len }),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, token)| Mutation::Replace { at, token }),
    ]
}

/// Byte offset of the `n`-th character boundary (mod the count), so edits never split one.
fn boundary(text: &str, n: usize) -> usize {
    let count = text.chars().count() + 1;
    text.char_indices()
        .map(|(i, _)| i)
        .chain(std::iter::once(text.len()))
        .nth(n % count)
        .unwrap_or(0)
}

fn apply(text: &str, m: &Mutation) -> String {
    let mut t = text.to_string();
    match *m {
        Mutation::Delete { at, len } => {
            let a = boundary(&t, at);
            let b = boundary(&t[a..], len) + a;
            t.replace_range(a..b.max(a), "");
        }
        Mutation::Insert { at, token } => {
            let a = boundary(&t, at);
            t.insert_str(a, TOKENS[token]);
        }
        Mutation::Duplicate { at, len } => {
            let a = boundary(&t, at);
            let b = boundary(&t[a..], len) + a;
            let piece = t[a..b.max(a)].to_string();
            t.insert_str(a, &piece);
        }
        Mutation::Replace { at, token } => {
            let a = boundary(&t, at);
            let b = boundary(&t[a..], 1) + a;
            t.replace_range(a..b.max(a), TOKENS[token]);
        }
    }
    t
}

#[test]
fn mutated_recipes_never_panic() {
    let strategy = (0..SEEDS.len(), proptest::collection::vec(mutation(), 1..6));
    runner(3000)
        .run(&strategy, |(seed, mutations)| {
            let mut text = SEEDS[seed].to_string();
            for m in &mutations {
                text = apply(&text, m);
            }
            let checked = check(&text);
            // `hotm fmt` keeps the meaning (it checks the tree itself) and is idempotent.
            if let Ok(formatted) = hotm::lang::format::format(&text) {
                prop_assert_eq!(
                    hotm::lang::format::format(&formatted).ok(),
                    Some(formatted.clone())
                );
            }
            assert_well_formed(&checked)
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

/// Offsets of a seed that are code (not inside a comment or a string).
fn code_offsets(text: &str) -> Vec<usize> {
    let mut out = Vec::new();
    let mut in_comment = false;
    let mut in_string = false;
    let bytes = text.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        if in_comment {
            if b == b'\n' {
                in_comment = false;
            }
            continue;
        }
        if in_string {
            if b == b'"' {
                in_string = false;
            }
            continue;
        }
        if b == b'/' && bytes.get(i + 1) == Some(&b'/') {
            in_comment = true;
            continue;
        }
        if b == b'"' {
            in_string = true;
            continue;
        }
        out.push(i);
    }
    out
}

#[test]
fn recipes_broken_on_purpose_always_report_an_error() {
    // Characters the grammar never accepts outside comments and strings, and brackets that
    // leave the text unbalanced: inserted anywhere in code, the recipe cannot be valid.
    const BREAKERS: &[&str] = &["@", "$", "#", "?", ";", "&", "{", "(", "[", "}", ")", "]"];
    let strategy = (0..SEEDS.len(), any::<usize>(), 0..BREAKERS.len());
    runner(2000)
        .run(&strategy, |(seed, at, breaker)| {
            let seed_text = SEEDS[seed];
            let offsets = code_offsets(seed_text);
            let at = offsets[at % offsets.len()];
            let mut text = seed_text.to_string();
            text.insert_str(at, BREAKERS[breaker]);
            let checked = check(&text);
            prop_assert!(
                checked.has_errors(),
                "no error for {:?} at {at}",
                BREAKERS[breaker]
            );
            assert_well_formed(&checked)
        })
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn seeds_are_valid() {
    // The mutations start from valid recipes (so "broken on purpose" means the insertion).
    for seed in SEEDS {
        let checked = check(seed);
        assert!(!checked.has_errors(), "{}", checked.render(false));
    }
}
