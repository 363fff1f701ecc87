//! The adaptive loop of `examples/adapt.rs` (a background mesh from the
//! P1 interpolation error of a circular front, four rounds) against its
//! bar: the last round's L2 interpolation error at most a third of a
//! uniform mesh's with the same node count, and the last round's node
//! count within 10 % of the round before (the loop converges).
//!
//! `cargo test --release --test adapt -- --nocapture` prints the table.

#[path = "../examples/adapt.rs"]
#[allow(dead_code)]
mod adapt;

#[test]
fn the_adaptive_loop_beats_a_uniform_mesh_and_converges() {
    let rounds = adapt::run(&adapt::SETTINGS);
    assert_eq!(rounds.len(), adapt::SETTINGS.rounds + 1);
    println!("round   nodes   L2 error   time (s)");
    for (k, r) in rounds.iter().enumerate() {
        println!("{k:>5} {:>7} {:>10.3e} {:>10.3}", r.nodes, r.l2, r.seconds);
    }
    let last = rounds[rounds.len() - 1];
    let before = rounds[rounds.len() - 2];
    let (nodes, uniform_l2) = adapt::uniform_with_nodes(last.nodes);
    println!("uniform {nodes:>7} {uniform_l2:>10.3e}");
    let same = nodes as f64 / last.nodes as f64;
    assert!(
        (0.97..=1.03).contains(&same),
        "the uniform mesh has {nodes} nodes, the adapted one {}",
        last.nodes
    );
    assert!(
        last.l2 <= uniform_l2 / 3.0,
        "adapted L2 error {} against the uniform mesh's {uniform_l2}",
        last.l2
    );
    let change = last.nodes as f64 / before.nodes as f64;
    assert!(
        (0.9..=1.1).contains(&change),
        "round {} has {} nodes, the round before {}",
        rounds.len() - 1,
        last.nodes,
        before.nodes
    );
}
