//! The longest and deepest expressions the parser accepts still evaluate without exhausting
//! the stack, with a margin: they run on a 512 KiB thread (a quarter of a test thread's
//! 2 MiB, an eighth of a main thread's 8 MiB); longer ones are refused with a diagnostic.

use hotm::MemoryWorld;

fn on_small_stack(f: impl FnOnce() + Send + 'static) {
    let handle = std::thread::Builder::new().stack_size(512 * 1024).spawn(f);
    let joined = handle.map(|h| h.join());
    assert!(matches!(joined, Ok(Ok(()))), "ran out of stack or panicked");
}

#[test]
fn deepest_accepted_nesting_evaluates() {
    on_small_stack(|| {
        let depth = hotm::lang::syntax::MAX_NESTING - 2;
        let text = format!(
            "let a = {}1 mm{}\n",
            "(1 mm + ".repeat(depth),
            ")".repeat(depth)
        );
        let loaded = hotm::load_text(&MemoryWorld::new(), "x.amr", &text, &[]);
        assert!(loaded.diagnostics.is_empty(), "{:?}", loaded.diagnostics);
        let text = format!(
            "scene s {{ laser {{ power = {}1 W{} }} }}\n",
            "[".repeat(60),
            "]".repeat(60)
        );
        let checked = hotm::check_text(&MemoryWorld::new(), "x.amr", &text);
        assert!(checked.has_errors());
    });
}

#[test]
fn longest_accepted_expression_evaluates() {
    on_small_stack(longest);
}

fn longest() {
    let n = hotm::lang::syntax::MAX_OPERATORS;
    let text = format!("let a = 1 mm{}\n", " + 1 mm".repeat(n));
    let loaded = hotm::load_text(&MemoryWorld::new(), "x.amr", &text, &[]);
    assert!(loaded.diagnostics.is_empty(), "{:?}", loaded.diagnostics);
    // Summed left to right, as the evaluator does.
    let mut sum = 1e-3;
    for _ in 0..n {
        sum += 1e-3;
    }
    assert_eq!(loaded.recipe.lets[0].display, format!("{sum} m"));
    let text = format!("let a = 1 mm{}\n", " + 1 mm".repeat(n + 1));
    let loaded = hotm::load_text(&MemoryWorld::new(), "x.amr", &text, &[]);
    assert_eq!(loaded.diagnostics.len(), 1);
}
