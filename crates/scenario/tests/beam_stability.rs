//! The linearised sampled loop with a beam's segments in its state (`scenario::stability`):
//! the stiff thesis beam behaves as the rigid object does (α = 1 stable, the internal-force loop
//! of gain 3.5 not), and with a soft beam whose first bending mode lies in the loop's band,
//! finding (e) revisited: without friction the α = 0 joint-space law loses stability through a
//! non-oscillating mode of the arms against the beam's static stiffness — no beam mode — while
//! α = 0.5 and the operational-space laws destabilise nothing; friction stabilises α = 0.

use std::path::{Path, PathBuf};

use scenario::Scenario;
use scenario::stability::{Spectrum, spectrum};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn spectrum_of(scenario: &str, variant: &str, sets: &[&str]) -> Spectrum {
    let file = root().join(format!("scenarios/{scenario}.toml"));
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = Scenario::from_file(&file, &sets).unwrap_or_else(|e| panic!("{e}"));
    let spec = s.runs.into_iter().find(|r| r.name == variant).unwrap();
    spectrum(&spec, &file, &root().join("models"), ports::CONTROL_PERIOD)
        .unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_stiff_beam_loop_is_stable_without_the_force_loop_and_not_with_it() {
    let plain = spectrum_of("compress-5mm-beam", "joint-a1", &[]);
    let looped = spectrum_of("compress-5mm-beam", "joint-a1-loop", &[]);
    eprintln!(
        "ρ = {} without, {} with the loop",
        plain.spectral_radius, looped.spectral_radius
    );
    assert!(plain.spectral_radius < 1.0);
    // About the predicted equilibrium, refined: a fixed point of the map to 1e-9.
    assert!(
        plain.fixed_point_residual < 1e-9,
        "{}",
        plain.fixed_point_residual
    );
    assert!(looped.spectral_radius > 1.0);
}

#[test]
fn finding_e_with_a_soft_beam_names_an_arm_mode_not_a_beam_mode() {
    let frictionless = ["plant.friction=false"];
    for variant in ["joint-a05", "operational-a05"] {
        let s = spectrum_of("beam-modes", variant, &frictionless);
        eprintln!("{variant}: ρ = {}", s.spectral_radius);
        assert!(
            s.spectral_radius < 1.0,
            "{variant}: ρ = {}",
            s.spectral_radius
        );
    }
    let s = spectrum_of("beam-modes", "joint-a0", &frictionless);
    let m = s.dominant_mode.as_ref().expect("a beam's dominant mode");
    eprintln!("joint-a0: ρ = {}, {m:?}", s.spectral_radius);
    assert!(s.spectral_radius > 1.0 && m.growth_per_s > 0.0);
    assert!(m.beam_energy_fraction < 0.01, "{m:?}");
    assert!(m.frequency_hz < 1.0, "{m:?}");
    // The held beam's first mode is in the loop's band (below its 250 Hz Nyquist frequency),
    // far from the destabilised mode.
    assert!(
        m.nearest_beam_mode.1 > 20.0 && m.nearest_beam_mode.1 < 250.0,
        "{m:?}"
    );
    let with_friction = spectrum_of("beam-modes", "joint-a0", &[]);
    assert!(with_friction.spectral_radius < 1.0);
}
