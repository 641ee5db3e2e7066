//! A variant compiled once into what runs. [`Variant::compile`] reads its cell (the arms placed
//! in W, the start solved), resolves its controller (every default worked out) and decides the
//! kind of run; the run, the logbook, the linearisation, the summary, sweeps and the Python
//! package all take the compiled variant, so none of them reads the cell file again, resolves
//! the controller again or decides again which experiment it is.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::InputError;
use crate::cell::Cell;
use crate::controllers::{JointGains, ResolvedController};
pub use crate::spec::RunKind;
use crate::spec::RunSpec;

/// A variant of a scenario, compiled: its spec as read, the cell it runs in, its resolved
/// controller and its kind of run.
#[derive(Debug, Clone)]
pub struct Variant {
    /// The variant as the scenario file (and its overrides) gave it, read strictly.
    pub spec: RunSpec,
    /// The scenario file it comes from.
    pub file: PathBuf,
    /// The cell file (`spec.cell`, relative to the scenario file).
    pub cell_file: PathBuf,
    /// The cell, read once: both arms placed in W and the start solved
    /// ([`Cell::start_config`]).
    pub cell: Arc<Cell>,
    /// The controller with every default worked out: what builds the law and what the summary
    /// and the log print.
    pub controller: ResolvedController,
    pub kind: RunKind,
    /// A beam object built once, between the end effectors at the start, for the predictor, the
    /// object's inertia, the linearisation's mode analysis and the log's shapes (each plant
    /// builds its own bodies from the design at its initial poses, the same ones). `None` for the other objects, and for a design
    /// that cannot span this cell's grasps: the plant then refuses it, naming why.
    pub beam: Option<Arc<beam::Beam>>,
}

impl Variant {
    /// Compiles `spec` (a variant of the scenario file `file`, read and checked by
    /// [`crate::Scenario::from_file`]); model names of its cell resolve in `models_dir`.
    pub fn compile(spec: &RunSpec, file: &Path, models_dir: &Path) -> Result<Self, InputError> {
        let cell_file = spec.cell_file(file);
        let cell = Cell::from_file(&cell_file, models_dir)?;
        Self::in_cell(spec, file, cell_file, Arc::new(cell))
    }

    /// Compiles `spec` in a cell already read from `cell_file` (the variants of one scenario
    /// may share theirs).
    pub fn in_cell(
        spec: &RunSpec,
        file: &Path,
        cell_file: PathBuf,
        cell: Arc<Cell>,
    ) -> Result<Self, InputError> {
        let arms = cell.arms.len();
        // The per-arm fields: one entry per arm of the cell.
        let per_arm = [
            (
                "controller.arm_mass_estimate",
                "factor",
                spec.controller.arm_mass_estimate.as_ref().map(Vec::len),
            ),
            (
                "controller.kp",
                "list of gains",
                spec.controller.kp.as_ref().and_then(JointGains::lists),
            ),
            (
                "controller.kd",
                "list of gains",
                spec.controller.kd.as_ref().and_then(JointGains::lists),
            ),
            (
                "spatial.start.q",
                "joint list",
                (spec.spatial.as_ref())
                    .and_then(|s| s.start.as_ref())
                    .map(|s| s.q.len()),
            ),
        ];
        for (field, what, given) in per_arm {
            if let Some(given) = given.filter(|&n| n != arms) {
                return Err(InputError::new(
                    file,
                    format!("variants (`{}`).{field}", spec.name),
                    format!("one {what} per arm: {given} given, the cell has {arms} arms"),
                ));
            }
        }
        let ee = &cell.start_config.ee;
        let beam = spec
            .object
            .beam_design()
            .and_then(|d| d.build(&ee[0], &ee[1]).ok())
            .map(Arc::new);
        let mut variant = Self {
            beam,
            controller: spec.controller(arms),
            kind: RunKind::of(spec),
            spec: spec.clone(),
            file: file.to_path_buf(),
            cell_file,
            cell,
        };
        if variant.kind == RunKind::SpatialRegulation {
            // The laws of dimension 6 take their gains from the true cell at the start, built
            // for the arms' joint count.
            let gains = crate::whole_arm_gains::on_whole_arm_joints!(
                &variant,
                whole_arm_gains_on(&variant)
            )?;
            variant.controller = variant.controller.clone().with_whole_arms(gains);
        }
        Ok(variant)
    }

    /// The variant's name.
    pub fn name(&self) -> &str {
        &self.spec.name
    }

    /// An input error at `field` of this variant (`variants (`<name>`).<field>`).
    pub fn input_error(&self, field: &str, reason: impl Into<String>) -> InputError {
        InputError::new(
            &self.file,
            format!("variants (`{}`).{field}", self.spec.name),
            reason.into(),
        )
    }
}

/// [`crate::whole_arm_gains::whole_arm_gains`] on arms of `N` joints.
fn whole_arm_gains_on<const N: usize, const K: usize>(
    variant: &Variant,
) -> Result<crate::controllers::WholeArmGains, InputError> {
    let bad = |field: &str, e: String| variant.input_error(field, e);
    // Two arms' whole-arm runs project on the cell's plane (`crate::spatial::whole_arm_planar`):
    // a cell without one hears about it here, first.
    if K == 2 {
        variant.cell.planar()?;
    }
    let truth = control::SpatialCell::<N, K>::from_cell(&variant.cell)
        .map_err(|e| bad("cell", e.to_string()))?;
    let q0 = truth.from_full(&variant.cell.start_config.q_full);
    crate::whole_arm_gains::whole_arm_gains(&variant.controller, &variant.cell, &truth, &q0)
        .map_err(|(field, e)| bad(field, e.to_string()))
}
