//! The maximal RPI set of the paper car's error dynamics against its tube ([INVARIANT] item 4):
//! certified, containing Z, inside the constraints the tightening spends, and measured.

use nalgebra::DVector;
use tubesynth::invariant::{certify_autonomous, recovery_sets, InvariantSettings};
use tubesynth::polytope::{Zonotope, ZonotopeLimits};
use tubesynth::tube::synthesize;
use tubesynth::vehicle::{VehicleFile, DEFAULT_VEHICLE};

#[test]
fn the_error_dynamics_maximal_rpi_set_contains_z_and_keeps_the_tightening() {
    let syn = synthesize(&VehicleFile::parse(DEFAULT_VEHICLE).unwrap()).unwrap();
    // a small volume budget: the 2-D block exactly, the 4-D one bracketed (the exact 4-D volume
    // takes 15 s; `examples/error_recovery.rs` measures it)
    let blocks = recovery_sets(&syn, &InvariantSettings::default(), 2_000_000).unwrap();
    assert_eq!(blocks.len(), 2);
    for (b, tb) in blocks.iter().zip(&syn.tube.blocks) {
        let set = b.outcome.set.as_ref().unwrap();
        assert!(b.outcome.invariant, "{}: {}", b.name, b.outcome.note);
        // an independent re-check of A_K O ⊕ W̃ ⊆ O on the stored rows
        let nb = b.states.len();
        let ak =
            nalgebra::DMatrix::from_fn(nb, nb, |i, j| syn.design.ak[(b.states[i], b.states[j])]);
        let wt = Zonotope::new(DVector::zeros(nb), tb.w_tilde.clone())
            .unwrap()
            .to_polytope(&ZonotopeLimits::default())
            .unwrap();
        let cert = certify_autonomous(&ak, &b.constraints, Some(&wt), set.hrep().unwrap()).unwrap();
        assert!(cert.holds(), "{}: {}", b.name, cert.describe());
        // Z_b ⊆ O_b by Z's exact support function on every row of O_b
        assert!(
            b.z_inclusion_slack >= -1e-9,
            "{}: {}",
            b.name,
            b.z_inclusion_slack
        );
        // O_b within E_b, whose box rows are Z_b's box hull: the half-widths agree with Z's
        for i in 0..nb {
            assert!(
                b.radii[i] <= b.z_radii[i] * (1.0 + 1e-6),
                "{} state {i}",
                b.name
            );
            assert!(
                b.radii[i] >= b.z_radii[i] * (1.0 - 1e-6),
                "{} state {i}",
                b.name
            );
        }
        // vol Z_b ≤ vol O_b ≤ vol box hull(Z_b), with the bracket's lower end
        assert!(b.volume >= b.z_volume.lower * (1.0 - 1e-9), "{}", b.name);
        assert!(b.volume <= b.box_volume * (1.0 + 1e-9), "{}", b.name);
    }
    // the 2-D block's Z volume is exact: it agrees with the polygon's area
    let lon = &blocks[1];
    assert!(lon.z_volume.exact);
    let area = syn.tube.blocks[1]
        .z
        .to_polytope(&ZonotopeLimits::default())
        .unwrap()
        .volume()
        .unwrap();
    assert!(
        (lon.z_volume.lower - area).abs() <= 1e-9 * area,
        "{} vs {area}",
        lon.z_volume.lower
    );
    // measured (docs/invariant.md): the longitudinal O is 1.11 × Z, strictly larger
    let (lo, hi) = lon.volume_ratio();
    assert!(lo > 1.05 && hi < 1.2, "{lo} {hi}");
}
