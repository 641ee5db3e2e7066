//! The sampling between plant and law: resolver-difference velocities, computation delay, and
//! the state a linearisation carries.

use nalgebra::DVector;
use ports::{ArmCommand, ArmMeasurement, Command, Measurement};
use scenario::sampling::{Sampling, VelocitySource};

const T: f64 = ports::CONTROL_PERIOD;

fn measurement(q: [[f64; 3]; 2], qd: [[f64; 3]; 2]) -> Measurement {
    let mut m = Measurement {
        time: 0.0,
        arms: vec![ArmMeasurement::zeros(3), ArmMeasurement::zeros(3)],
    };
    for k in 0..2 {
        m.arms[k].q = DVector::from_column_slice(&q[k]);
        m.arms[k].qd = DVector::from_column_slice(&qd[k]);
    }
    m
}

#[test]
fn difference_velocities_are_exact_for_uniform_motion_and_zero_at_the_start() {
    let v = [[0.3, -0.2, 1.0], [0.0, 0.5, -0.7]];
    let mut s = Sampling::new(VelocitySource::Difference, 0, T);
    for k in 0..4 {
        let t = k as f64 * T;
        let q = v.map(|a| a.map(|w| 0.1 + w * t));
        let mut m = measurement(q, [[9.0; 3]; 2]);
        s.measure(&mut m);
        for (arm, va) in m.arms.iter().zip(&v) {
            for (got, want) in arm.qd.iter().zip(va) {
                let want = if k == 0 { 0.0 } else { *want };
                assert!((got - want).abs() < 1e-12, "tick {k}: {got} vs {want}");
            }
        }
    }
    // Exact velocities are left as measured.
    let mut s = Sampling::new(VelocitySource::Exact, 0, T);
    let mut m = measurement([[0.0; 3]; 2], [[9.0; 3]; 2]);
    s.measure(&mut m);
    assert!(m.arms.iter().all(|a| a.qd.iter().all(|&x| x == 9.0)));
}

fn torques(c: &Command) -> Vec<DVector<f64>> {
    (c.arms.iter())
        .map(|a| match a {
            ArmCommand::Torque(t) => t.clone(),
            ArmCommand::Position { .. } => panic!("torques expected"),
        })
        .collect()
}

#[test]
fn a_delay_of_d_periods_applies_each_command_d_periods_later() {
    for delay in [0, 1, 3] {
        let mut s = Sampling::new(VelocitySource::Exact, delay, T);
        let commands: Vec<Command> = (0..8)
            .map(|k| Command {
                arms: vec![
                    ArmCommand::Torque(DVector::from_element(3, k as f64)),
                    ArmCommand::Torque(DVector::from_element(3, -(k as f64))),
                ],
            })
            .collect();
        for (k, c) in commands.iter().enumerate() {
            let applied = torques(s.actuate(c));
            // Before the first command has waited `delay` periods it stands in for the earlier ones.
            let expected = k.saturating_sub(delay) as f64;
            assert_eq!(
                applied[0],
                DVector::from_element(3, expected),
                "delay {delay}, tick {k}"
            );
            assert_eq!(applied[1], DVector::from_element(3, -expected));
        }
    }
}

#[test]
fn the_state_round_trips_and_a_rest_state_repeats_the_answer() {
    let dofs = [3, 3];
    let mut s = Sampling::new(VelocitySource::Difference, 2, T);
    assert_eq!(s.state_len(&dofs), 6 * 3);
    let z: Vec<f64> = (0..18).map(|k| k as f64 * 0.5).collect();
    s.set_state(&dofs, &z);
    assert_eq!(s.state(&dofs), z);
    // The state drives what comes next: the previous positions give the velocity, the oldest
    // queued torques are applied first.
    let mut m = measurement([[1.0, 1.5, 2.0], [2.5, 3.0, 3.5]], [[0.0; 3]; 2]);
    s.measure(&mut m);
    assert!(
        m.arms
            .iter()
            .all(|a| a.qd.iter().all(|&v| (v - 1.0 / T).abs() < 1e-9))
    );
    let applied = torques(s.actuate(&Command::zero_torque(&dofs)));
    assert_eq!(applied[0].as_slice(), &z[6..9]);
    assert_eq!(applied[1].as_slice(), &z[9..12]);
    let q = [0.1; 6];
    let tau = [7.0; 6];
    let rest = s.rest_state(&q, &tau);
    assert_eq!(rest.len(), 18);
    assert_eq!(&rest[..6], &q);
    assert!(rest[6..].iter().all(|&v| v == 7.0));
    assert!(
        Sampling::new(VelocitySource::Exact, 0, T)
            .state(&dofs)
            .is_empty()
    );
}
