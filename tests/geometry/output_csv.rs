//! CSV files read back with a plain split-and-parse: probe histories, the solidification table
//! and the ExaCA layouts (text `x,y,z,tm,ts,cr` and binary `.catemp`, as described in LLNL/ExaCA
//! `examples/README.md`, problem type R).

use glam::DVec3;
use std::path::PathBuf;

use hotm::output::csv::{
    exaca_catemp, write_exaca_catemp, write_exaca_csv, write_solidification_csv, CsvError,
    ProbeHistory,
};
use hotm::output::isotherm_velocity::isotherm_velocities;
use hotm::output::solidification::{
    ObservedStep, SolidificationRecorder, SolidificationThresholds,
};

fn scratch_folder(label: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("hotm-test-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    folder
}

/// Header and rows of a CSV text; an empty field reads as `None`.
fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<Option<f64>>>) {
    assert!(text.ends_with('\n'), "last line ends with a newline");
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|line| {
            let fields: Vec<Option<f64>> = line
                .split(',')
                .map(|f| {
                    if f.is_empty() {
                        None
                    } else {
                        Some(f.parse::<f64>().unwrap_or_else(|_| panic!("{f:?}")))
                    }
                })
                .collect();
            assert_eq!(fields.len(), header.len(), "row {line:?}");
            fields
        })
        .collect();
    (header, rows)
}

#[test]
fn probe_history_reads_back_exactly() {
    let folder = scratch_folder("probe-csv");
    let mut history = ProbeHistory::new(&["center", "edge_50um", "deep.1"]).unwrap();
    let rows: Vec<(f64, [f64; 3])> = (0..25)
        .map(|k| {
            let t = 1.0e-6 * k as f64 + 1.0e-7 / 3.0;
            (
                t,
                [
                    300.0 + 1.0e6 * t,
                    300.0 + 2.0e5 * t * t.sqrt(),
                    300.0 + 1.0 / 7.0,
                ],
            )
        })
        .collect();
    for (time_s, temperatures) in &rows {
        history.record(*time_s, temperatures).unwrap();
        // Rewritten after every row, like a run keeps it current.
        history.write_csv(&folder.join("probes.csv")).unwrap();
    }
    let text = std::fs::read_to_string(folder.join("probes.csv")).unwrap();
    let (header, read_rows) = read_csv(&text);
    assert_eq!(header, ["time_s", "center_K", "edge_50um_K", "deep.1_K"]);
    assert_eq!(read_rows.len(), rows.len());
    for ((time_s, temperatures), read) in rows.iter().zip(&read_rows) {
        assert_eq!(read[0], Some(*time_s));
        for (value, read_value) in temperatures.iter().zip(&read[1..]) {
            assert_eq!(*read_value, Some(*value));
        }
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

/// `plan::validate` refuses exactly the probe names `ProbeHistory` cannot take as columns, so
/// a plan that passes validation never fails at the probe writer.
#[test]
fn plan_validation_and_the_probe_writer_agree_on_names() {
    let name_sets: [&[&str]; 7] = [
        &["a", "a"],
        &["has,comma"],
        &[""],
        &["quote\""],
        &["side 50um"],
        &["centre", "edge_50um", "deep.1", "x-2"],
        &["é"],
    ];
    let compiled = hotm::compile_file(
        &hotm::FsWorld::default(),
        "recipes/verify/eagar-tsai.amr",
        &[],
        None,
    )
    .unwrap();
    for names in name_sets {
        let mut plan = compiled.plan.clone().unwrap();
        plan.outputs.probes = names
            .iter()
            .map(|n| hotm::plan::Probe {
                name: n.to_string(),
                position_m: [0.0; 3],
            })
            .collect();
        let refused_by_plan = hotm::plan::validate(&plan)
            .iter()
            .any(|d| d.code == hotm::Code::ProbeName);
        let refused_by_writer = ProbeHistory::new(names).is_err();
        assert_eq!(refused_by_plan, refused_by_writer, "{names:?}");
    }
}

#[test]
fn probe_history_refuses_bad_names_rows_and_times() {
    for names in [&["a", "a"][..], &["has,comma"], &[""], &["quote\""]] {
        assert!(
            matches!(ProbeHistory::new(names), Err(CsvError::BadProbeName { .. })),
            "{names:?}"
        );
    }
    let mut history = ProbeHistory::new(&["a", "b"]).unwrap();
    assert!(matches!(
        history.record(0.0, &[1.0]),
        Err(CsvError::LengthMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    history.record(0.0, &[1.0, 2.0]).unwrap();
    assert!(matches!(
        history.record(0.0, &[1.0, 2.0]),
        Err(CsvError::BadTime { .. })
    ));
    assert!(matches!(
        history.record(f64::NAN, &[1.0, 2.0]),
        Err(CsvError::BadTime { .. })
    ));
    assert_eq!(history.n_rows(), 1);
}

/// A recorder fed a planar front `T = T0 + G (x - V t)` over points on a line, plus one point
/// with zero gradient and one that never melts.
fn recorded_front() -> (Vec<DVec3>, SolidificationRecorder, f64, f64) {
    let thresholds = SolidificationThresholds {
        solidus_k: 1600.0,
        liquidus_k: 1650.0,
    };
    let gradient_k_per_m = 1.0e6;
    let velocity_m_per_s = 0.2;
    let n_front = 30;
    let mut positions: Vec<DVec3> = (0..n_front)
        .map(|i| DVec3::new(2.5e-6 * i as f64, 1.0e-4, -3.0e-5))
        .collect();
    positions.push(DVec3::ZERO); // zero-gradient point
    positions.push(DVec3::ONE); // never melts
    let n_points = positions.len();
    let mut recorder = SolidificationRecorder::new(n_points, thresholds).unwrap();
    let mut temperatures = vec![0.0; n_points];
    let mut gradients = vec![DVec3::ZERO; n_points];
    for step in 0..=1200 {
        let t = 1.0e-6 * step as f64;
        for point_idx in 0..n_front {
            temperatures[point_idx] =
                1700.0 + gradient_k_per_m * (positions[point_idx][0] - velocity_m_per_s * t);
            gradients[point_idx] = DVec3::new(gradient_k_per_m, 0.0, 0.0);
        }
        temperatures[n_front] = 1700.0 - 2.0e5 * t;
        gradients[n_front] = DVec3::ZERO;
        temperatures[n_front + 1] = 300.0;
        recorder
            .observe(&ObservedStep {
                time_s: t,
                temperature_k: &temperatures,
                temperature_gradient_k_per_m: &gradients,
            })
            .unwrap();
    }
    (positions, recorder, gradient_k_per_m, velocity_m_per_s)
}

#[test]
fn solidification_table_has_the_documented_columns_and_values() {
    let folder = scratch_folder("solidification-csv");
    let (positions, recorder, gradient_k_per_m, velocity_m_per_s) = recorded_front();
    let path = folder.join("solidification.csv");
    // The front points lie on a line: the fit's gradient is the one along it, exact here.
    let velocities = isotherm_velocities(&positions, &recorder, 6.0e-6, false);
    write_solidification_csv(&path, &positions, &recorder, &velocities).unwrap();
    let (header, rows) = read_csv(&std::fs::read_to_string(&path).unwrap());
    assert_eq!(
        header,
        [
            "x_m",
            "y_m",
            "z_m",
            "melt_time_s",
            "solidification_time_s",
            "cooling_rate_K_per_s",
            "gradient_K_per_m",
            "velocity_m_per_s"
        ]
    );
    // 30 front points plus the zero-gradient point; the cold point is absent.
    assert_eq!(rows.len(), 31);
    for (row, (point_idx, event)) in rows.iter().zip(recorder.solidified()) {
        let position = positions[point_idx];
        assert_eq!(
            row[..3],
            [Some(position[0]), Some(position[1]), Some(position[2])]
        );
        assert_eq!(row[3], Some(event.melt_time_s));
        assert_eq!(row[4], Some(event.solidification_time_s));
        assert_eq!(row[5], Some(event.cooling_rate_k_per_s));
        assert_eq!(row[6], Some(event.gradient_k_per_m));
        assert_eq!(row[7], velocities[point_idx]);
        if point_idx < 30 {
            assert!(
                (event.velocity_m_per_s().unwrap() - velocity_m_per_s).abs()
                    < 1.0e-9 * velocity_m_per_s
            );
            let expected_time = (1700.0 + gradient_k_per_m * position[0] - 1600.0)
                / (gradient_k_per_m * velocity_m_per_s);
            assert!((row[4].unwrap() - expected_time).abs() < 1.0e-15);
            assert!((row[7].unwrap() - velocity_m_per_s).abs() < 1.0e-9 * velocity_m_per_s);
        } else {
            // The zero-gradient point solidifies alone (no neighbour in its molten interval).
            assert_eq!(event.velocity_m_per_s(), None);
            assert_eq!(row[7], None, "no neighbours: empty velocity field");
        }
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

#[test]
fn exaca_text_and_binary_layouts_hold_one_row_per_liquidus_event() {
    let folder = scratch_folder("exaca");
    let (positions, recorder, gradient_k_per_m, velocity_m_per_s) = recorded_front();
    write_exaca_csv(&folder.join("temperatures.csv"), &positions, &recorder).unwrap();
    let (header, rows) =
        read_csv(&std::fs::read_to_string(folder.join("temperatures.csv")).unwrap());
    assert_eq!(header, ["x", "y", "z", "tm", "ts", "cr"]);
    // ExaCA's header check (LLNL/ExaCA src/CAparsefiles.cpp, checkForHeaderValues): the first six
    // columns, case-insensitive, are x, y, z, tm, tl|ts, r|cr. Myna (ORNL-MDF/Myna,
    // FileReducedSolidification) wants exactly x, y, z, tm, ts, cr.
    let accepted: [&[&str]; 6] = [&["x"], &["y"], &["z"], &["tm"], &["tl", "ts"], &["r", "cr"]];
    for (column, options) in header.iter().zip(accepted) {
        assert!(
            options.contains(&column.to_lowercase().as_str()),
            "{column}"
        );
    }
    let events = recorder.liquidus_events();
    assert_eq!(rows.len(), events.len());
    assert_eq!(rows.len(), 31);
    for (row, event) in rows.iter().zip(events) {
        let position = positions[event.point_idx];
        let expected = [
            position[0],
            position[1],
            position[2],
            event.melt_time_s,
            event.liquidus_time_s,
            event.cooling_rate_k_per_s,
        ];
        assert_eq!(row.iter().map(|v| v.unwrap()).collect::<Vec<_>>(), expected);
        assert!(event.liquidus_time_s > event.melt_time_s);
        if event.point_idx < 30 {
            let cooling_rate = gradient_k_per_m * velocity_m_per_s;
            assert!((event.cooling_rate_k_per_s - cooling_rate).abs() < 1.0e-9 * cooling_rate);
        }
    }
    let catemp_path = folder.join("temperatures.catemp");
    write_exaca_catemp(&catemp_path, &positions, &recorder).unwrap();
    let bytes = std::fs::read(&catemp_path).unwrap();
    assert_eq!(bytes, exaca_catemp(&positions, &recorder).unwrap());
    assert_eq!(bytes.len(), 6 * 8 * events.len());
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let from_text: Vec<f64> = rows.iter().flatten().map(|v| v.unwrap()).collect();
    assert_eq!(values, from_text);
    // Positions must match the recorder's points.
    assert!(matches!(
        write_exaca_csv(&folder.join("bad.csv"), &positions[1..], &recorder),
        Err(CsvError::LengthMismatch { .. })
    ));
    assert!(!folder.join("bad.csv").exists());
    std::fs::remove_dir_all(&folder).unwrap();
}
