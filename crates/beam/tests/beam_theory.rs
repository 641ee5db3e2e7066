//! The discretised beam against beam theory: a clamped beam's static deflections under end
//! loads (closed forms of Euler–Bernoulli bending plus Timoshenko shear, axial, torsion), the
//! discretisation's order of convergence, and the bending frequencies of free–free and
//! clamped–clamped beams, `ω_n = (β_n L)² √(EI / ρ A L⁴)`.

use beam::modes::{Boundary, ModeKind, frequencies};
use beam::presets::{DEFAULT_SEGMENTS, uniform};
use beam::statics::cantilever_tip;
use beam::{Beam, Material, Section};
use nalgebra::Vector6;

/// A slender bronze bar, 1 m of 12 mm × 10 mm (L/h ≥ 83: Euler–Bernoulli holds within 0.3 %
/// for three modes, so the comparison measures the discretisation).
const LENGTH: f64 = 1.0;
const SECTION: Section = Section::Rectangle {
    width: 0.012,
    height: 0.010,
};

fn bar(segments: usize) -> Beam {
    Beam::new(&uniform(SECTION, Material::BRONZE, segments, 0.0), LENGTH).unwrap()
}

struct Constants {
    ea: f64,
    kga: f64,
    gj: f64,
    ei_y: f64,
    ei_z: f64,
    rho_a: f64,
}

fn constants() -> Constants {
    let m = Material::BRONZE;
    let [iy, iz] = SECTION.second_moments();
    Constants {
        ea: m.young * SECTION.area(),
        kga: SECTION.shear_coefficient(m.poisson()) * m.shear * SECTION.area(),
        gj: m.shear * SECTION.torsion_constant(),
        ei_y: m.young * iy,
        ei_z: m.young * iz,
        rho_a: m.density * SECTION.area(),
    }
}

fn load(axis: usize, value: f64) -> Vector6<f64> {
    let mut v = Vector6::zeros();
    v[axis] = value;
    v
}

fn relative(got: f64, want: f64) -> f64 {
    (got - want).abs() / want.abs()
}

/// Tip deflections at the default N, each against its closed form (P = 10 N, M = T = 1 N·m).
#[test]
fn clamped_beam_deflections_match_the_closed_forms_within_one_percent() {
    let c = constants();
    let beam = bar(DEFAULT_SEGMENTS);
    let (p, m, l) = (10.0, 1.0, LENGTH);
    let cases = [
        (
            "axial PL/EA",
            cantilever_tip(&beam, &load(0, p))[0],
            p * l / c.ea,
        ),
        (
            "bending in x–z PL³/3EI_y + PL/κGA",
            cantilever_tip(&beam, &load(2, p))[2],
            p * l.powi(3) / (3.0 * c.ei_y) + p * l / c.kga,
        ),
        (
            "its slope PL²/2EI_y",
            -cantilever_tip(&beam, &load(2, p))[4],
            p * l * l / (2.0 * c.ei_y),
        ),
        (
            "bending in x–y PL³/3EI_z + PL/κGA",
            cantilever_tip(&beam, &load(1, p))[1],
            p * l.powi(3) / (3.0 * c.ei_z) + p * l / c.kga,
        ),
        (
            "end moment: slope ML/EI_y",
            cantilever_tip(&beam, &load(4, m))[4],
            m * l / c.ei_y,
        ),
        (
            "end moment: deflection ML²/2EI_y",
            -cantilever_tip(&beam, &load(4, m))[2],
            m * l * l / (2.0 * c.ei_y),
        ),
        (
            "torsion TL/GJ",
            cantilever_tip(&beam, &load(3, m))[3],
            m * l / c.gj,
        ),
    ];
    for (name, got, want) in cases {
        let e = relative(got, want);
        eprintln!("{name}: {got:.6e} against {want:.6e} ({e:.2e})");
        assert!(e < 0.01, "{name}: {got:e} against {want:e}, {e:.2e}");
    }
}

/// The bending deflection under an end force converges at second order in ℓ = L/N: the
/// joints' rotations are a midpoint quadrature of the curvature (the least-squares slope of
/// log error against log N, between N = 5 and 80).
#[test]
fn the_bending_error_falls_at_second_order_in_the_segment_length() {
    let c = constants();
    let p = 10.0;
    let exact = p * LENGTH.powi(3) / (3.0 * c.ei_y) + p * LENGTH / c.kga;
    let points: Vec<(f64, f64)> = [5, 10, 20, 40, 80]
        .iter()
        .map(|&n| {
            let got = cantilever_tip(&bar(n), &load(2, p))[2];
            ((n as f64).ln(), relative(got, exact).ln())
        })
        .collect();
    let k = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / k,
        points.iter().map(|p| p.1).sum::<f64>() / k,
    );
    let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    eprintln!("order of convergence {:.3}", -slope);
    assert!((-slope - 2.0).abs() < 0.1, "order {:.3}", -slope);
}

/// `(β_n L)` of the first three bending modes, the same for free–free and clamped–clamped
/// Euler–Bernoulli beams (roots of `cos βL cosh βL = 1`).
const BETA_L: [f64; 3] = [4.730_040_745, 7.853_204_624, 10.995_607_84];

#[test]
fn the_first_three_bending_frequencies_are_within_two_percent_of_beam_theory() {
    let c = constants();
    let beam = bar(DEFAULT_SEGMENTS);
    for boundary in [Boundary::FreeFree, Boundary::ClampedClamped] {
        for (kind, ei) in [(ModeKind::BendingXz, c.ei_y), (ModeKind::BendingXy, c.ei_z)] {
            let got = frequencies(&beam, boundary, kind, 3);
            assert_eq!(got.len(), 3, "{boundary:?} {kind:?}");
            for (n, (w, bl)) in got.iter().zip(BETA_L).enumerate() {
                let want = bl * bl * (ei / (c.rho_a * LENGTH.powi(4))).sqrt();
                let e = relative(*w, want);
                eprintln!(
                    "{boundary:?} {kind:?} mode {}: {:.2} Hz against {:.2} Hz ({e:.2e})",
                    n + 1,
                    w / std::f64::consts::TAU,
                    want / std::f64::consts::TAU
                );
                assert!(e < 0.02, "{boundary:?} {kind:?} mode {}: {e:.3e}", n + 1);
            }
        }
    }
}

/// The thesis' object's condensed stiffness — what the predictor and the steady states see —
/// depends on N only through the discretisation: N = 30 is within 1 % of N = 120 on every
/// diagonal entry, and the in-plane bending entries converge (successive differences N = 15 →
/// 30 → 60 shrink by more than 4: the pieces' ends fall inside segments, which a finer N
/// resolves too, so the rate is not the uniform bar's clean second order).
#[test]
fn the_condensed_stiffness_converges_in_n() {
    let length = 0.0984;
    let k = |n: usize| {
        let mut spec = beam::presets::thesis(length);
        spec.segments = n;
        beam::statics::condense(&Beam::new(&spec, length).unwrap()).end_to_end()
    };
    let (k15, k30, k60, k120) = (k(15), k(30), k(60), k(120));
    for i in 0..6 {
        let e = relative(k30[(i, i)], k120[(i, i)]);
        eprintln!(
            "K[{i},{i}]: N = 30 {:.6e}, N = 120 {:.6e} ({e:.2e})",
            k30[(i, i)],
            k120[(i, i)]
        );
        assert!(e < 0.01, "entry {i}: {e:e}");
    }
    // In-plane bending: deflection along z, rotation about y (entries 2 and 4).
    for i in [2, 4] {
        let ratio = (k15[(i, i)] - k30[(i, i)]) / (k30[(i, i)] - k60[(i, i)]);
        eprintln!("K[{i},{i}]: successive differences shrink by {ratio:.2}");
        assert!(ratio > 4.0, "entry {i}: ratio {ratio}");
    }
}
