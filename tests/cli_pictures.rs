//! `hotm run --out DIR` with `pictures()`: the melt-pool section and top view are written as
//! PNGs that decode, show the isotherm contour, and leave no temporary files behind.

mod common;
use common::cli::{assert_success, decode_png_file, hotm};

/// Decode a PNG: (width, height, RGB bytes).

#[test]
fn eagar_tsai_with_pictures_writes_section_and_top_view() {
    let folder = std::env::temp_dir().join(format!("hotm-pictures-{}", std::process::id()));
    let out_dir = folder.join("out");
    std::fs::create_dir_all(&folder).unwrap();
    let recipe = std::fs::read_to_string("recipes/verify/eagar-tsai.amr").unwrap();
    let with_pictures = recipe.replace(
        "melt_pool(isotherm = 1563 K)",
        "melt_pool(isotherm = 1563 K)\n    pictures()",
    );
    assert_ne!(recipe, with_pictures, "the recipe's output block changed");
    let recipe_path = folder.join("eagar-tsai-pictures.amr");
    std::fs::write(&recipe_path, with_pictures).unwrap();
    let out = hotm()
        .arg("run")
        .arg(&recipe_path)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_success(&out);
    for name in ["melt-pool-section.png", "melt-pool-top.png"] {
        let (width, height, rgb) = decode_png_file(&out_dir.join(name));
        assert_eq!(width, hotm::output::melt_pool_png::WIDTH_PX, "{name}");
        assert!(height > 200, "{name}: height {height}");
        // The isotherm contour is drawn in cyan (0, 220, 255): a pool exists, so its contour
        // must cover some pixels (the legend swatch alone is 72 pixels).
        let cyan = rgb.chunks(3).filter(|p| p == &[0, 220, 255]).count();
        assert!(cyan > 150, "{name}: only {cyan} contour pixels");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&out_dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    std::fs::remove_dir_all(&folder).unwrap();
}
