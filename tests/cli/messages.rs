//! Messages that misled (issue 12, item 5), beside their golden cases: a byte-order mark is
//! accepted, the usual spellings of compound units mean the same unit, an event file with
//! commas is read like one with spaces, and a source line of a megabyte is not echoed whole.

use hotm::MemoryWorld;

/// The SI value and unit of each top-level `let` of `text` (which must load cleanly).
fn lets(text: &str) -> Vec<String> {
    let loaded = hotm::load_text(&MemoryWorld::new(), "m.amr", text, &[]);
    assert!(
        loaded.diagnostics.is_empty(),
        "{}",
        hotm::render(&loaded.diagnostics, &loaded.sources, false)
    );
    loaded
        .recipe
        .lets
        .iter()
        .map(|l| l.display.clone())
        .collect()
}

#[test]
fn a_byte_order_mark_is_accepted() {
    assert_eq!(lets("\u{feff}let p = 150 W\n"), ["150 W"]);
    let checked = hotm::check_text(&MemoryWorld::new(), "m.amr", "\u{feff}// a comment\n");
    assert!(checked.diagnostics.is_empty(), "{:?}", checked.diagnostics);
}

#[test]
fn compound_unit_spellings_agree() {
    let text = "let a = 20 W/(m K)\nlet b = 20 W/m/K\nlet c = 20 W/m K\nlet d = 20 W/(m*K)\nlet e = 20 W m^-1 K^-1\nlet f = 20 W/(m * K)\n";
    let values = lets(text);
    assert!(values.iter().all(|v| v == "20 W/(m K)"), "{values:?}");
    // Every factor after a `/` divides: J/kg/K and J/kg K are J/(kg K).
    let values = lets("let a = 500 J/kg/K\nlet b = 500 J/kg K\nlet c = 500 J/(kg K)\n");
    assert!(values.iter().all(|v| v == "500 J/(kg K)"), "{values:?}");
    // A unit still stops before the next entry on its line.
    assert_eq!(lets("let v = 1 m/s let w = 2 m/s\n"), ["1 m/s", "2 m/s"]);
}

#[test]
fn an_event_file_with_commas_reads_as_with_spaces() {
    let spaces = "Mode X(m) Y(m) Z(m) Power(W) tParam\n1 -0.0005 0.0 0.0 0.0 0.0\n0 0.0005 0.0 0.0 150.0 0.8\n";
    let commas = "Mode,X(m),Y(m),Z(m),Power(W),tParam\n1,-0.0005,0.0,0.0,0.0,0.0\n0, 0.0005, 0.0, 0.0, 150.0, 0.8\n";
    let a = hotm::scan::read_ornl(spaces, hotm::scan::LengthUnit::Metre).unwrap();
    let b = hotm::scan::read_ornl(commas, hotm::scan::LengthUnit::Metre).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.len(), 1);
    // Decimal commas are refused at their line, not read as more columns.
    let european = "Mode X Y Z Power tParam\n0 0,5 0 0 150 0,8\n";
    let e = hotm::scan::read_ornl(european, hotm::scan::LengthUnit::Millimetre).unwrap_err();
    assert_eq!(e.line, 2);
    assert!(e.message.contains("mixes spaces and commas"), "{e}");
}

#[test]
fn a_megabyte_line_is_shown_shortened() {
    let text = format!(
        "// {}\nlet a = 2 W + 1 mm {}\n",
        "x".repeat(1 << 20),
        "// y".repeat(1 << 18)
    );
    let checked = hotm::check_text(&MemoryWorld::new(), "long.amr", &text);
    let rendered = checked.render(false);
    assert!(rendered.len() < 5_000, "{} bytes rendered", rendered.len());
    // The header gives the line and column of the file, the labels stay visible.
    assert!(rendered.contains("[long.amr:2:15]"), "{rendered}");
    assert!(rendered.contains("this is a power (W)"), "{rendered}");
    assert!(rendered.contains("let a = 2 W + 1 mm"), "{rendered}");
}

#[test]
fn a_label_far_into_a_long_line_keeps_its_column() {
    let text = format!("let a = {}2 W + 1 mm\n", "1 W + ".repeat(40));
    let checked = hotm::check_text(&MemoryWorld::new(), "far.amr", &text);
    let rendered = checked.render(false);
    let column = text.find("2 W + 1 mm").unwrap() + 7;
    assert!(
        rendered.contains(&format!("[far.amr:1:{column}]")),
        "{rendered}"
    );
    assert!(rendered.contains("..."), "{rendered}");
}
