//! How large a variant's log can grow, known before it runs: the run refuses to start when its
//! logs would not fit the output folder (issue "a newcomer's path").
//!
//! The log is made as [`Logbook::create`] makes it, on a sink that counts bytes instead of
//! writing them and without compression: the once-only records (robot description, parameters,
//! metadata, attachments) are counted exactly; then [`FLUSH_TICKS`] ticks are logged in which
//! every number has its longest JSON form ([`FILL`], 24 characters) and every integer and
//! flag its longest one, so each tick's records are at least as long as a real tick's. The
//! file itself is zstd-compressed in chunks, so it is smaller than this bound: over every log
//! of the golden runs (ten scenarios on both plants, `tests/golden.rs` prints the range) the
//! bound is 4.1–14.8 times the written file.
//! A contact grasp's ticks are filled the same way: every pad touching with
//! [`MAX_DRAWN_POINTS`] points (its cone drawn), and one byte more per pad, for `/grasp/pads`'
//! `in_contact`: the filler's `true` draws the cone, a real `false` is one character longer.
//! Attachments are never compressed, and zstd cannot grow a chunk by more than its frame
//! overhead (a few bytes per chunk of 1 MiB), so the bound holds for the file too.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use control::{Telemetry, TelemetrySpace};
use cooperative::planar::PlanarCooperative;
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector2, Vector3, Vector6};
use ports::{ArmCommand, ArmMeasurement, Command, Measurement};
use scenario::RunKind;
use scenario::run::Tick;
use sim::Truth;
use sim::contact::{ContactPoint, ContactTruth, PadReading};

use crate::contact::MAX_DRAWN_POINTS;
use crate::{FLUSH_TICKS, LogError, LogInfo, Logbook};

/// A number whose shortest round-trip JSON form is as long as a finite `f64`'s can be (sign,
/// 17 significant digits, a three-digit exponent) and whose square and products stay normal.
pub const FILL: f64 = -1.234_567_890_123_456_7e-100;

/// The size of one variant's log, bytes, before compression.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LogSize {
    /// Everything written before the first tick (exact).
    pub header: u64,
    /// The most one tick can add (records, message indexes and chunk framing per tick).
    pub per_tick: u64,
}

impl LogSize {
    /// The most a log of `ticks` control ticks can take on disk, bytes.
    pub fn bound(&self, ticks: u64) -> u64 {
        self.header
            .saturating_add(self.per_tick.saturating_mul(ticks))
    }
}

/// The [`LogSize`] of the log [`Logbook::create`] would make for `info`; writes nothing.
pub fn log_size(info: &LogInfo) -> Result<LogSize, LogError> {
    let count = Arc::new(AtomicU64::new(0));
    let name = std::path::Path::new(info.variant.name());
    let mut log = Logbook::create_on(name, info, Some(Arc::clone(&count)))?;
    let header = count.load(Ordering::Relaxed);
    let dofs: Vec<usize> = (0..log.cell.arms.len())
        .map(|k| log.free_joints(k).count())
        .collect();
    let pads = log.contact.as_ref().map(|c| c.object.pads.len());
    let filler = Filler::new(&dofs, log.beam.len(), log.kind, pads);
    for _ in 0..FLUSH_TICKS {
        log.tick(&filler.tick())?;
    }
    log.flush()?;
    let per_tick =
        (count.load(Ordering::Relaxed) - header).div_ceil(FLUSH_TICKS) + pads.unwrap_or(0) as u64;
    Ok(LogSize { header, per_tick })
}

/// A tick of a cell with `dofs[k]` moving joints on arm `k`, every value at its longest.
struct Filler {
    measurement: Measurement,
    telemetry: Telemetry,
    truth: Truth,
    /// Two arms: their planar reference (more have none).
    reference: Option<PlanarCooperative>,
    command: Command,
    internal: Vec<f64>,
}

impl Filler {
    /// `pads`: a contact grasp's number of pads.
    fn new(dofs: &[usize], segments: usize, kind: RunKind, pads: Option<usize>) -> Self {
        let v = |n: usize| DVector::from_element(n, FILL);
        // A pose with no zero component: a zero would be left out of the protobuf of `/tf`.
        let pose = Isometry3::from_parts(
            Translation3::new(FILL, FILL, FILL),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.3, 0.2, 0.1)),
        );
        let mut telemetry = Telemetry {
            space: match kind {
                RunKind::PlanarRegulation => TelemetrySpace::Planar,
                _ => TelemetrySpace::Spatial,
            },
            time: FILL,
            external_wrench: [FILL; 6],
            manipulability: FILL,
            ..Telemetry::default()
        };
        // The entries the logs write: `K` arms' (two arms: the planar ones within them).
        let arms = dofs.len();
        telemetry.task_error[..6 * arms].fill(FILL);
        telemetry.internal_wrench[..6 * (arms - 1)].fill(FILL);
        for (k, &n) in dofs.iter().enumerate() {
            telemetry.dofs[k] = n;
            telemetry.joint_error[k].fill(FILL);
            telemetry.sigma_min[k] = FILL;
            telemetry.sigma_estimate[k].fill(FILL);
            telemetry.damping[k] = FILL;
        }
        Self {
            measurement: Measurement {
                time: FILL,
                arms: (dofs.iter())
                    .map(|&n| ArmMeasurement {
                        q: v(n),
                        qd: v(n),
                        wrench: Vector6::repeat(FILL),
                        wrench_saturated: false,
                    })
                    .collect(),
            },
            telemetry,
            truth: Truth {
                time: FILL,
                q: dofs.iter().map(|&n| v(n)).collect(),
                qd: dofs.iter().map(|&n| v(n)).collect(),
                // More than two arms apart (their object's bars from each grasp to the centroid
                // have a length and a direction); two on one pose, as they always were.
                ee: (0..arms)
                    .map(|k| match arms {
                        2 => pose,
                        _ => Isometry3::from_parts(
                            Translation3::new(
                                FILL * (1.0 + 0.1 * k as f64),
                                FILL * (1.0 - 0.1 * k as f64),
                                FILL,
                            ),
                            pose.rotation,
                        ),
                    })
                    .collect(),
                wrench: vec![Vector6::repeat(FILL); dofs.len()],
                torque: dofs.iter().map(|&n| v(n)).collect(),
                torque_saturations: vec![u64::MAX; dofs.len()],
                closure_residual: (FILL, FILL),
                object_segments: vec![pose; segments],
                contact: pads.map(|n| contact_filler(n, &pose)),
            },
            reference: (arms == 2).then_some(PlanarCooperative {
                p_a: Vector2::repeat(FILL),
                theta_a: FILL,
                p_r: Vector2::repeat(FILL),
                theta_r: FILL,
            }),
            command: Command {
                arms: dofs.iter().map(|&n| ArmCommand::Torque(v(n))).collect(),
            },
            internal: vec![FILL; 6 * (arms - 1)],
        }
    }

    fn tick(&self) -> Tick<'_> {
        Tick {
            time: 0.0,
            measurement: &self.measurement,
            telemetry: &self.telemetry,
            truth: &self.truth,
            reference: self.reference.as_ref(),
            spatial_reference: None,
            command: &self.command,
            internal_world: scenario::run::InternalComponents::of(&self.internal),
        }
    }
}

/// A contact grasp of `pads` pads, every one touching at [`MAX_DRAWN_POINTS`] points, every
/// value at its longest; the normals unit vectors with no zero component (a zero would be left
/// out of `/scene`'s protobuf).
fn contact_filler(pads: usize, pose: &Isometry3<f64>) -> ContactTruth {
    let fill = Vector3::repeat(FILL);
    let normal = Vector3::new(0.6, 0.48, 0.64);
    ContactTruth {
        pose: *pose,
        twist: Vector6::repeat(FILL),
        points: (0..pads)
            .flat_map(|pad| {
                (0..MAX_DRAWN_POINTS).map(move |_| ContactPoint {
                    pad,
                    point: fill,
                    normal,
                    normal_force: FILL,
                    tangential_force: fill,
                })
            })
            .collect(),
        pads: vec![
            PadReading {
                in_contact: true,
                centre: fill,
                normal,
                wrench: Vector6::repeat(FILL),
                normal_force: FILL,
                tangential_force: FILL,
                friction_use: FILL,
                slip: FILL,
            };
            pads
        ],
    }
}
