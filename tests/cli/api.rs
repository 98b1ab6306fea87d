//! The library's public surface used as an embedder would: `examples/embed.rs` compiles a
//! recipe from a string, runs it with its own observer and writes the outputs; the melt pool
//! it reads and the files its manifest lists are checked here, and the refusals that come
//! before any kernel work (the output folder, the memory limit).

#[path = "../../examples/embed.rs"]
#[allow(dead_code)]
mod embed;

#[test]
fn the_embedding_example_runs_a_recipe_and_writes_its_outputs() {
    let out = std::env::temp_dir().join(format!("hotm-api-embed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let (report, counter) = embed::embed(&out).unwrap();

    // A melt pool of a 120 W, 100 um spot at 1 m/s: tens to hundreds of um each way.
    let pool = report.simulation.melt_pool.as_ref().expect("a melt pool");
    for (name, value) in [
        ("length", pool.length_m),
        ("width", pool.width_m),
        ("depth", pool.depth_m),
    ] {
        assert!(
            value.is_finite() && value > 10e-6 && value < 600e-6,
            "{name} {value} m"
        );
    }
    assert!(pool.depth_m < pool.width_m, "{pool:?}");
    assert_eq!(pool.isotherm_k, 1700.0);
    let results = &report.simulation.results;
    assert!(report.simulation.peak_temperature_k > 1750.0);
    assert!(
        results.balance_error.abs() < 1e-6,
        "{}",
        results.balance_error
    );
    // The caller's observer saw every accepted step.
    assert_eq!(counter.steps, results.counts.steps);
    assert!(counter.steps > 0 && counter.hottest_k > 1700.0);
    let summary = report.summary.melt_pool.as_ref().unwrap();
    assert_eq!(summary.length_m, pool.length_m);

    // The manifest lists what was written, and it is there.
    let manifest = report.manifest.as_ref().expect("a manifest");
    assert!(manifest.complete);
    for name in [
        "summary.json",
        "plan.json",
        "probes.csv",
        "probes.png",
        "melt-pool-section.png",
        "melt-pool-top.png",
    ] {
        assert!(manifest.files.iter().any(|f| f == name), "{manifest:?}");
    }
    for name in &manifest.files {
        assert!(out.join(name).is_file(), "{name}");
    }
    let on_disk: hotm::Manifest = serde_json::from_str(
        &std::fs::read_to_string(out.join(hotm::output::folder::MANIFEST)).unwrap(),
    )
    .unwrap();
    assert_eq!(&on_disk, manifest);
    let summary: hotm::Summary =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary.melt_pool.unwrap().depth_m, pool.depth_m);
    std::fs::remove_dir_all(&out).unwrap();
}

/// The example's recipe compiled, for the refusals below.
fn example_plan() -> hotm::Plan {
    let loaded = hotm::load_text(&hotm::MemoryWorld::new(), "demo.amr", embed::RECIPE, &[]);
    let (plan, diagnostics) = hotm::compile(&loaded, None);
    plan.unwrap_or_else(|| panic!("{}", hotm::render(&diagnostics, &loaded.sources, false)))
}

/// A file in place of the output folder is refused before the build: the observer sees no
/// step and the file is left as it was.
#[test]
fn an_output_folder_that_cannot_be_written_is_refused_before_the_run() {
    let plan = example_plan();
    let file = std::env::temp_dir().join(format!("hotm-api-file-{}", std::process::id()));
    std::fs::write(&file, "mine").unwrap();
    let mut counter = embed::StepCounter::default();
    let error = hotm::run_to_folder(&plan, &hotm::RunSettings::default(), &mut counter, &file)
        .expect_err("refused");
    assert!(
        matches!(
            error,
            hotm::RunError::Folder(hotm::FolderError::NotWritable { .. })
        ),
        "{error}"
    );
    assert_eq!(counter.steps, 0);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
    std::fs::remove_file(&file).unwrap();
}

/// A plan over the memory limit is refused with the estimate before the folder is made.
#[test]
fn a_plan_over_the_memory_limit_is_refused_before_the_folder_is_made() {
    let plan = example_plan();
    let out = std::env::temp_dir().join(format!("hotm-api-limit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let settings = hotm::RunSettings {
        memory_limit_bytes: Some(1 << 20),
        ..hotm::RunSettings::default()
    };
    let error =
        hotm::run_to_folder(&plan, &settings, &mut hotm::NoObserver, &out).expect_err("refused");
    match &error {
        hotm::RunError::MemoryLimit {
            scene,
            needed_bytes,
            limit_bytes,
            ..
        } => {
            assert_eq!(scene, "demo");
            assert!(needed_bytes > limit_bytes, "{error}");
        }
        other => panic!("not the memory refusal: {other}"),
    }
    assert!(!out.exists());
}
