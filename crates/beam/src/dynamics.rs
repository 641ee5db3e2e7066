//! The beam as a moving body: its segments' state in W, the wrenches of its joints, and one
//! implicit step of the whole chain `[end 1, segments, end 2]` that both ends may join with
//! their own coordinates (an arm's joints), so that the stiff beam needs no small time step.
//!
//! Each joint is a [`Spring`] between two frames in beam axes, one on each body, coincident at
//! rest at `x_j` — the same 6-DOF spring as the thesis' compliant object, so the wrench law is
//! written once. A segment's state is the pose of its centre-of-mass frame (beam axes at rest)
//! and its twist `ν = [v_c; ω]` (W). Its generalised force is `[f; μ_c]` (moment about the
//! centre of mass).
//!
//! The step is the θ-method on `M ν̇ = f(x, ν)`, linearised once per step (linearly implicit):
//! `x⁺ = x + h (ν + θ Δν)`, `M Δν = h ((1 − θ) f + θ f⁺)` with
//! `f⁺ − f ≈ −Gᵀ K_W h (G ν + θ G Δν) − Gᵀ D_W G Δν` per joint (`G` the map from the bodies'
//! velocities to the joint's relative twist, `K_W`, `D_W` the joint's gains in W), so
//! `(M + hθ Gᵀ D_W G + h²θ² Gᵀ K_W G) Δν = h f − h²θ Gᵀ K_W G ν`. θ = 1 is backward Euler:
//! L-stable, it lets the kHz modes of a metal beam settle quasi-statically within a 1 ms step
//! (the plants' choice); θ = ½ is the trapezoidal rule, which keeps the energy of a linear
//! undamped beam (the free-vibration checks). The matrix is block-tridiagonal along the chain:
//! solved by block Cholesky in O(N).

use cooperative::held_object::{HeldObject, Spring};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Matrix6, Rotation3, Translation3, UnitQuaternion,
    Vector3, Vector6,
};

use crate::chain::Beam;

/// The beam's rest frame in W for grasps at `x1`, `x2`: origin at grasp 1, `x` towards grasp 2,
/// `y` and `z` the nearest of grasp 1's axes turned with it (for grasp 2 on grasp 1's `z`, the
/// beam's `x, y, z` are grasp 1's `z, x, y`).
pub fn beam_frame(x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> Isometry3<f64> {
    let d = x1.inverse_transform_vector(&(x2.translation.vector - x1.translation.vector));
    // Cyclic permutation x → z, y → x, z → y, then the shortest turn of z onto d.
    let cyclic = Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, 1.0, 0.0, //
        0.0, 0.0, 1.0, //
        1.0, 0.0, 0.0,
    ));
    let turn = UnitQuaternion::rotation_between(&Vector3::z(), &d).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    Isometry3::from_parts(
        x1.translation,
        x1.rotation * turn * UnitQuaternion::from_rotation_matrix(&cyclic),
    )
}

/// One end of the chain in a step.
#[derive(Debug)]
pub enum End<'a> {
    /// No grasp: the joint to it is absent (a free end).
    Free,
    /// A grasp whose motion is given: pose and twist `[ṗ; ω]` (W) at the step's start, held.
    Prescribed {
        pose: Isometry3<f64>,
        twist: Vector6<f64>,
    },
    /// A grasp on a body with its own coordinates `u` (n of them): `M u̇ = force − Jᵀ h` with
    /// `h` the wrench it exerts on the beam. `delta` receives `Δu` of the step.
    Attached {
        pose: Isometry3<f64>,
        twist: Vector6<f64>,
        /// n × n.
        mass: &'a DMatrix<f64>,
        /// n, every force on the body but the beam's.
        force: &'a DVector<f64>,
        /// 6 × n: `u̇ ↦` the grasp's twist (W).
        jacobian: &'a DMatrix<f64>,
        /// n.
        velocity: &'a DVector<f64>,
        delta: &'a mut DVector<f64>,
    },
}

impl End<'_> {
    fn frame(&self) -> Option<(&Isometry3<f64>, &Vector6<f64>)> {
        match self {
            End::Free => None,
            End::Prescribed { pose, twist } | End::Attached { pose, twist, .. } => {
                Some((pose, twist))
            }
        }
    }
}

/// The beam with its state: built at rest between the grasps, then moved by [`BeamBody::step`].
#[derive(Debug, Clone)]
pub struct BeamBody {
    pub beam: Beam,
    /// Gravity, W, m/s².
    pub gravity: Vector3<f64>,
    /// The θ of the step (1: backward Euler, ½: trapezoidal).
    pub theta: f64,
    /// Segments' centre-of-mass frames (W).
    pub poses: Vec<Isometry3<f64>>,
    /// Segments' twists `[v_c; ω]` (W).
    pub twists: Vec<Vector6<f64>>,
    /// Beam axes at each grasp, in that end effector's frame.
    grasp_in_ee: [UnitQuaternion<f64>; 2],
    /// One spring per joint, at rest.
    springs: Vec<Spring>,
}

/// The velocity map of a segment at a point `r` from its centre (W): `[v + ω × r; ω]`.
fn point_map(r: &Vector3<f64>) -> Matrix6<f64> {
    let mut g = Matrix6::identity();
    g.fixed_view_mut::<3, 3>(0, 3).copy_from(&-r.cross_matrix());
    g
}

/// `blockdiag(R, R)`: a rotation acting on a twist or wrench.
pub(crate) fn blockdiag(r: &Matrix3<f64>) -> Matrix6<f64> {
    let mut b = Matrix6::zeros();
    b.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    b.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    b
}

/// A joint's wrenches `[h_a, h_b]`, the levers from the segments' centres to it and the
/// rotation of its frame on side a (W).
type JointState = (usize, [Vector6<f64>; 2], [Vector3<f64>; 2], Matrix3<f64>);

/// A joint's side: a segment (index) or a grasp (0 or 1).
#[derive(Clone, Copy)]
enum Side {
    Segment(usize),
    Grasp(usize),
}

impl BeamBody {
    /// At rest between end-effector frames `x1`, `x2` (the beam of `beam` must span them).
    pub fn new(
        beam: Beam,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        gravity: Vector3<f64>,
    ) -> Self {
        let frame = beam_frame(x1, x2);
        let at = |x: f64| frame * Translation3::new(x, 0.0, 0.0);
        let poses = beam.segments.iter().map(|s| at(s.com)).collect();
        let springs = beam
            .joints
            .iter()
            .map(|j| {
                let f = at(j.at);
                Spring::new(
                    Matrix6::from_diagonal(&j.stiffness),
                    Matrix6::from_diagonal(&j.damping),
                    &f,
                    &f,
                )
            })
            .collect();
        let n = beam.segments.len();
        Self {
            gravity,
            theta: 1.0,
            poses,
            twists: vec![Vector6::zeros(); n],
            grasp_in_ee: [
                x1.rotation.inverse() * frame.rotation,
                x2.rotation.inverse() * frame.rotation,
            ],
            springs,
            beam,
        }
    }

    /// The beam-axes frame at grasp `k` for the end effector at `x`.
    pub fn grasp_frame(&self, k: usize, x: &Isometry3<f64>) -> Isometry3<f64> {
        Isometry3::from_parts(x.translation, x.rotation * self.grasp_in_ee[k])
    }

    /// The two sides of joint `j`.
    fn sides(&self, j: usize) -> [Side; 2] {
        let n = self.beam.segments.len();
        [
            if j == 0 {
                Side::Grasp(0)
            } else {
                Side::Segment(j - 1)
            },
            if j == n {
                Side::Grasp(1)
            } else {
                Side::Segment(j)
            },
        ]
    }

    /// Frame and twist of joint `j`'s frame on `side`, and for a segment the lever from its
    /// centre to the joint (W).
    fn joint_frame(
        &self,
        j: usize,
        side: Side,
        ends: &[Option<(&Isometry3<f64>, &Vector6<f64>)>; 2],
    ) -> Option<(Isometry3<f64>, Vector6<f64>, Vector3<f64>)> {
        match side {
            Side::Grasp(k) => {
                let (x, v) = ends[k]?;
                Some((self.grasp_frame(k, x), *v, Vector3::zeros()))
            }
            Side::Segment(i) => {
                let local = self.beam.joints[j].at - self.beam.segments[i].com;
                let pose = self.poses[i] * Translation3::new(local, 0.0, 0.0);
                let r = pose.translation.vector - self.poses[i].translation.vector;
                let t = self.twists[i];
                let w = t.fixed_rows::<3>(3).into_owned();
                let v = t.fixed_rows::<3>(0) + w.cross(&r);
                Some((pose, Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z), r))
            }
        }
    }

    /// Wrenches of every present joint: `(j, [h_a, h_b], frames)`, `h` what each side's frame
    /// exerts on the joint (W, moment about the frame's origin, the joint point).
    fn joint_wrenches(
        &self,
        ends: &[Option<(&Isometry3<f64>, &Vector6<f64>)>; 2],
    ) -> Vec<JointState> {
        let mut out = Vec::with_capacity(self.springs.len());
        for (j, spring) in self.springs.iter().enumerate() {
            let [a, b] = self.sides(j);
            let (Some(fa), Some(fb)) = (self.joint_frame(j, a, ends), self.joint_frame(j, b, ends))
            else {
                continue;
            };
            let h = spring.wrenches(&fa.0, &fb.0, &fa.1, &fb.1);
            out.push((
                j,
                h,
                [fa.2, fb.2],
                *fa.0.rotation.to_rotation_matrix().matrix(),
            ));
        }
        out
    }

    /// The wrenches `[h_1, h_2]` the end effectors at `x1`, `x2` with twists `v1`, `v2` exert
    /// on the beam in its current state (W, moments about each end-effector origin).
    pub fn grasp_wrenches(
        &self,
        x1: &Isometry3<f64>,
        x2: &Isometry3<f64>,
        v1: &Vector6<f64>,
        v2: &Vector6<f64>,
    ) -> [Vector6<f64>; 2] {
        let n = self.beam.segments.len();
        let ends = [Some((x1, v1)), Some((x2, v2))];
        let mut h = [Vector6::zeros(); 2];
        for (k, j) in [(0, 0), (1, n)] {
            let [a, b] = self.sides(j);
            let (Some(fa), Some(fb)) =
                (self.joint_frame(j, a, &ends), self.joint_frame(j, b, &ends))
            else {
                continue;
            };
            h[k] = self.springs[j].wrenches(&fa.0, &fb.0, &fa.1, &fb.1)[k];
        }
        h
    }

    /// The joints' forces on each segment, `[f; μ_c]` (W), without weight or inertia, for the
    /// grasps at `ends` (`None`: a free end).
    pub fn elastic_loads(
        &self,
        ends: &[Option<(&Isometry3<f64>, &Vector6<f64>)>; 2],
    ) -> Vec<Vector6<f64>> {
        let mut loads = vec![Vector6::zeros(); self.poses.len()];
        for (j, h, levers, _) in self.joint_wrenches(ends) {
            for (s, side) in self.sides(j).into_iter().enumerate() {
                if let Side::Segment(i) = side {
                    // The joint pushes the segment with −h at the joint point.
                    let f = -h[s].fixed_rows::<3>(0).into_owned();
                    let m = -h[s].fixed_rows::<3>(3).into_owned() + levers[s].cross(&f);
                    loads[i] += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
                }
            }
        }
        loads
    }

    /// Segment `i`'s inertia about its centre of mass in W.
    fn inertia_w(&self, i: usize) -> Matrix3<f64> {
        let r = self.poses[i].rotation.to_rotation_matrix();
        r.matrix() * Matrix3::from_diagonal(&self.beam.segments[i].inertia) * r.matrix().transpose()
    }

    /// One step of `h`: the segments and the attached ends' velocities move together; returns
    /// the wrenches `[h_1, h_2]` the grasps exerted on the beam at the step's start (zero at a
    /// free end). Attached ends get their `Δu`; their positions are the caller's to advance
    /// (`u⁺ = u + h (u̇ + θ Δu)`).
    pub fn step(&mut self, ends: &mut [End<'_>; 2], h: f64) -> [Vector6<f64>; 2] {
        let n = self.beam.segments.len();
        let theta = self.theta;
        let frames = [ends[0].frame(), ends[1].frame()];
        let frames = [
            frames[0].map(|(x, v)| (*x, *v)),
            frames[1].map(|(x, v)| (*x, *v)),
        ];
        let refs = [
            frames[0].as_ref().map(|(x, v)| (x, v)),
            frames[1].as_ref().map(|(x, v)| (x, v)),
        ];
        let joints = self.joint_wrenches(&refs);
        // Unknown blocks: [end 1 if attached] segments [end 2 if attached].
        let attached = ends.each_ref().map(|e| matches!(e, End::Attached { .. }));
        let first = usize::from(attached[0]);
        let blocks = first + n + usize::from(attached[1]);
        let size = |b: usize| -> usize {
            if b < first || b >= first + n {
                let k = if b < first { 0 } else { 1 };
                match &ends[k] {
                    End::Attached { mass, .. } => mass.nrows(),
                    _ => unreachable!("only attached ends are blocks"),
                }
            } else {
                6
            }
        };
        let mut diag: Vec<DMatrix<f64>> = (0..blocks)
            .map(|b| DMatrix::zeros(size(b), size(b)))
            .collect();
        // sub[b] couples block b + 1 with block b.
        let mut sub: Vec<DMatrix<f64>> = (0..blocks.saturating_sub(1))
            .map(|b| DMatrix::zeros(size(b + 1), size(b)))
            .collect();
        let mut rhs: Vec<DVector<f64>> = (0..blocks).map(|b| DVector::zeros(size(b))).collect();
        let mut velocity: Vec<DVector<f64>> =
            (0..blocks).map(|b| DVector::zeros(size(b))).collect();
        let mut grasp = [Vector6::zeros(); 2];
        // Inertia, weight, gyroscopic and the ends' own forces.
        for i in 0..n {
            let b = first + i;
            let m = self.beam.segments[i].mass;
            let iw = self.inertia_w(i);
            let w = self.twists[i].fixed_rows::<3>(3).into_owned();
            let d = &mut diag[b];
            for a in 0..3 {
                d[(a, a)] = m;
            }
            d.view_mut((3, 3), (3, 3)).copy_from(&iw);
            let gyro = -w.cross(&(iw * w));
            let f = self.gravity * m;
            rhs[b].copy_from(&(Vector6::new(f.x, f.y, f.z, gyro.x, gyro.y, gyro.z) * h));
            velocity[b].copy_from(&self.twists[i]);
        }
        for (k, end) in ends.iter().enumerate() {
            if let End::Attached {
                mass,
                force,
                velocity: u,
                ..
            } = end
            {
                let b = if k == 0 { 0 } else { blocks - 1 };
                diag[b].copy_from(mass);
                rhs[b].copy_from(&(*force * h));
                velocity[b].copy_from(u);
            }
        }
        // The joints: their forces and their stiffness and damping in the step's matrix.
        let block_of = |side: Side| -> Option<usize> {
            match side {
                Side::Segment(i) => Some(first + i),
                Side::Grasp(0) => attached[0].then_some(0),
                Side::Grasp(_) => attached[1].then_some(blocks - 1),
            }
        };
        for (j, hj, levers, r) in &joints {
            let sides = self.sides(*j);
            let joint = &self.beam.joints[*j];
            let rb = blockdiag(r);
            let k_w = rb * Matrix6::from_diagonal(&joint.stiffness) * rb.transpose();
            let d_w = rb * Matrix6::from_diagonal(&joint.damping) * rb.transpose();
            let gain = d_w * (h * theta) + k_w * (h * h * theta * theta);
            // The map from each side's velocities to its twist at the joint, `P_s`, and its
            // sign in the relative twist (side b's minus side a's).
            let sign = [-1.0, 1.0];
            let maps: [DMatrix<f64>; 2] = [0, 1].map(|s| match sides[s] {
                Side::Segment(_) => {
                    DMatrix::from_column_slice(6, 6, point_map(&levers[s]).as_slice())
                }
                Side::Grasp(k) => match &ends[k] {
                    End::Attached { jacobian, .. } => (*jacobian).clone(),
                    _ => DMatrix::zeros(6, 0),
                },
            });
            // Relative twist of the joint from every side that moves (a prescribed grasp
            // moves with its given twist).
            let mut rel = Vector6::zeros();
            for s in 0..2 {
                match sides[s] {
                    Side::Segment(i) => rel += point_map(&levers[s]) * self.twists[i] * sign[s],
                    Side::Grasp(k) => {
                        if let Some((_, v)) = &frames[k] {
                            rel += v * sign[s];
                        }
                    }
                }
            }
            let stiff = k_w * rel * (h * h * theta);
            let gain = DMatrix::from_column_slice(6, 6, gain.as_slice());
            for s in 0..2 {
                if let Side::Grasp(k) = sides[s] {
                    grasp[k] = hj[s];
                }
                let Some(bs) = block_of(sides[s]) else {
                    continue;
                };
                // The joint pushes side s with −h_s at the joint point; the stiffness term
                // `−h²θ σ_s P_sᵀ K_W rel`.
                let force = -hj[s] * h - stiff * sign[s];
                rhs[bs] += maps[s].transpose() * DVector::from_column_slice(force.as_slice());
                for t in 0..2 {
                    let Some(bt) = block_of(sides[t]) else {
                        continue;
                    };
                    let block = maps[s].transpose() * &gain * &maps[t] * (sign[s] * sign[t]);
                    if bs == bt {
                        diag[bs] += block;
                    } else if bs == bt + 1 {
                        sub[bt] += block;
                    }
                }
            }
        }
        let delta = solve_block_tridiagonal(diag, sub, rhs);
        // Advance the segments; hand the ends their Δu.
        for i in 0..n {
            let dv = Vector6::from_column_slice(delta[first + i].as_slice());
            let mid = self.twists[i] + dv * theta;
            let p = self.poses[i].translation.vector + mid.fixed_rows::<3>(0) * h;
            let turn = UnitQuaternion::from_scaled_axis(mid.fixed_rows::<3>(3) * h);
            self.poses[i] = Isometry3::from_parts(p.into(), turn * self.poses[i].rotation);
            self.twists[i] += dv;
        }
        for (k, end) in ends.iter_mut().enumerate() {
            if let End::Attached { delta: out, .. } = end {
                let b = if k == 0 { 0 } else { blocks - 1 };
                out.copy_from(&delta[b]);
            }
        }
        grasp
    }

    /// Kinetic energy of the segments, J.
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.poses.len())
            .map(|i| {
                let t = &self.twists[i];
                let v = t.fixed_rows::<3>(0);
                let w = t.fixed_rows::<3>(3).into_owned();
                0.5 * self.beam.segments[i].mass * v.norm_squared()
                    + 0.5 * w.dot(&(self.inertia_w(i) * w))
            })
            .sum()
    }

    /// Elastic energy of the joints (grasps at `ends`; `None`: free), J.
    pub fn elastic_energy(&self, ends: &[Option<(&Isometry3<f64>, &Vector6<f64>)>; 2]) -> f64 {
        let mut e = 0.0;
        for (j, spring) in self.springs.iter().enumerate() {
            let [a, b] = self.sides(j);
            if let (Some(fa), Some(fb)) =
                (self.joint_frame(j, a, ends), self.joint_frame(j, b, ends))
            {
                e += spring.energy(&fa.0, &fb.0);
            }
        }
        e
    }

    /// Potential energy of the segments' weight, J (zero at W's origin).
    pub fn gravity_energy(&self) -> f64 {
        self.poses
            .iter()
            .zip(&self.beam.segments)
            .map(|(p, s)| -s.mass * self.gravity.dot(&p.translation.vector))
            .sum()
    }

    pub fn is_finite(&self) -> bool {
        self.twists.iter().all(|t| t.iter().all(|v| v.is_finite()))
            && self
                .poses
                .iter()
                .all(|p| p.translation.vector.iter().all(|v| v.is_finite()))
    }
}

/// `A x = r` for the symmetric positive-definite block-tridiagonal `A` with diagonal blocks
/// `diag` and sub-diagonal blocks `sub` (`sub[b]` = `A_{b+1, b}`): block Cholesky, O(blocks).
fn solve_block_tridiagonal(
    mut diag: Vec<DMatrix<f64>>,
    sub: Vec<DMatrix<f64>>,
    mut rhs: Vec<DVector<f64>>,
) -> Vec<DVector<f64>> {
    let k = diag.len();
    let mut factors = Vec::with_capacity(k);
    for b in 0..k {
        if b > 0 {
            // A_b −= C A_{b−1}⁻¹ Cᵀ, r_b −= C A_{b−1}⁻¹ r_{b−1}, C = sub[b − 1].
            let chol: &nalgebra::Cholesky<f64, nalgebra::Dyn> = &factors[b - 1];
            let ct = sub[b - 1].transpose();
            let x = chol.solve(&ct);
            diag[b] -= &sub[b - 1] * x;
            let y = chol.solve(&rhs[b - 1]);
            let update = &sub[b - 1] * y;
            rhs[b] -= update;
        }
        let chol = diag[b].clone().cholesky().unwrap_or_else(|| {
            nalgebra::Cholesky::new_unchecked(DMatrix::from_element(
                diag[b].nrows(),
                diag[b].ncols(),
                f64::NAN,
            ))
        });
        factors.push(chol);
    }
    let mut x: Vec<DVector<f64>> = vec![DVector::zeros(0); k];
    for b in (0..k).rev() {
        let mut r = rhs[b].clone();
        if b + 1 < k {
            r -= sub[b].transpose() * &x[b + 1];
        }
        x[b] = factors[b].solve(&r);
    }
    x
}
