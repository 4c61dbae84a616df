//! The reach benchmark's world, shared with `examples/occupancy_timing.rs`.

use waitr::constraints::BoxObstacle;

/// 10 axis-aligned obstacles close to the arm: each 0.15 m beside one of
/// the swept boxes' centres (`centres`, taken in turn), 0.05 m above it.
pub fn beside(centres: &[[f64; 3]]) -> Vec<BoxObstacle> {
    (0..10)
        .map(|i| {
            let c = centres[i % centres.len()];
            let off = [0.15 * (i as f64).cos(), 0.15 * (i as f64).sin(), 0.05];
            BoxObstacle::axis_aligned([c[0] + off[0], c[1] + off[1], c[2] + off[2]], [0.05, 0.04, 0.03])
        })
        .collect()
}
