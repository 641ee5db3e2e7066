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
use crate::statics::point_map;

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
        /// 6 × n: `u̇ ↦` the grasp's twist (W), `twist = J u̇`.
        jacobian: &'a DMatrix<f64>,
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

/// The beam with its state: built straight between the grasps (settle it under its weight with
/// [`BeamBody::settle`]), then moved by [`BeamBody::step`].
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
    /// The beam's rest frame's rotation (W): every segment's at rest.
    rest_rotation: UnitQuaternion<f64>,
    /// One spring per joint, at rest.
    springs: Vec<Spring>,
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
            rest_rotation: frame.rotation,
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
        let frames = ends.each_ref().map(|e| e.frame().map(|(x, v)| (*x, *v)));
        let refs = [
            frames[0].as_ref().map(|(x, v)| (x, v)),
            frames[1].as_ref().map(|(x, v)| (x, v)),
        ];
        let joints = self.joint_wrenches(&refs);
        // The chain's blocks: the segments' 6 × 6 (fixed size), the attached ends' own.
        let mut chain = Chain::new(n, ends, h);
        for i in 0..n {
            let m = self.beam.segments[i].mass;
            let iw = self.inertia_w(i);
            let w = self.twists[i].fixed_rows::<3>(3).into_owned();
            let d = &mut chain.diag[i];
            *d = Matrix6::zeros();
            for a in 0..3 {
                d[(a, a)] = m;
            }
            d.fixed_view_mut::<3, 3>(3, 3).copy_from(&iw);
            let gyro = -w.cross(&(iw * w));
            let f = self.gravity * m;
            chain.rhs[i] = Vector6::new(f.x, f.y, f.z, gyro.x, gyro.y, gyro.z) * h;
        }
        let mut grasp = [Vector6::zeros(); 2];
        let sign = [-1.0, 1.0];
        for (j, hj, levers, r) in &joints {
            let sides = self.sides(*j);
            let joint = &self.beam.joints[*j];
            let rb = blockdiag(r);
            let k_w = rb * Matrix6::from_diagonal(&joint.stiffness) * rb.transpose();
            let d_w = rb * Matrix6::from_diagonal(&joint.damping) * rb.transpose();
            let gain = d_w * (h * theta) + k_w * (h * h * theta * theta);
            // Relative twist of the joint from every side that moves (a prescribed grasp with
            // its given twist), and the stiffness term `h²θ K_W rel`.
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
            for s in 0..2 {
                // The joint pushes side s with −h_s at the joint point, less the stiffness term.
                let force = -hj[s] * h - stiff * sign[s];
                match sides[s] {
                    Side::Segment(i) => {
                        let p = point_map(&levers[s]);
                        chain.rhs[i] += p.transpose() * force;
                        chain.diag[i] += p.transpose() * gain * p;
                    }
                    Side::Grasp(k) => {
                        grasp[k] = hj[s];
                        if let Some(e) = chain.ends[k].as_mut() {
                            e.rhs += e
                                .jacobian
                                .tr_mul(&DVector::from_column_slice(force.as_slice()));
                            let gj = DMatrix::from_column_slice(6, 6, gain.as_slice()) * e.jacobian;
                            e.diag += e.jacobian.tr_mul(&gj);
                        }
                    }
                }
            }
            // The coupling block of the two sides (σ_a σ_b = −1).
            match sides {
                [Side::Segment(a), Side::Segment(b)] => {
                    debug_assert_eq!(b, a + 1);
                    let (pa, pb) = (point_map(&levers[0]), point_map(&levers[1]));
                    chain.sub[a] -= pb.transpose() * gain * pa;
                }
                [Side::Grasp(k), Side::Segment(_)] | [Side::Segment(_), Side::Grasp(k)] => {
                    let at = if k == 0 { 1 } else { 0 };
                    let p = point_map(&levers[at]);
                    if let Some(e) = chain.ends[k].as_mut() {
                        let pg =
                            DMatrix::from_column_slice(6, 6, (p.transpose() * gain).as_slice());
                        e.coupling -= pg * e.jacobian;
                    }
                }
                [Side::Grasp(_), Side::Grasp(_)] => {}
            }
        }
        let (segments, ends_delta) = chain.solve();
        // Advance the segments; hand the ends their Δu.
        for (i, dv) in segments.iter().enumerate() {
            let mid = self.twists[i] + dv * theta;
            let p = self.poses[i].translation.vector + mid.fixed_rows::<3>(0) * h;
            let turn = UnitQuaternion::from_scaled_axis(mid.fixed_rows::<3>(3) * h);
            self.poses[i] = Isometry3::from_parts(p.into(), turn * self.poses[i].rotation);
            self.twists[i] += dv;
        }
        for (end, d) in ends.iter_mut().zip(ends_delta) {
            if let (End::Attached { delta: out, .. }, Some(d)) = (end, d) {
                out.copy_from(&d);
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

    pub fn is_finite(&self) -> bool {
        self.twists.iter().all(|t| t.iter().all(|v| v.is_finite()))
            && self
                .poses
                .iter()
                .all(|p| p.translation.vector.iter().all(|v| v.is_finite()))
    }
}

/// An attached end's blocks: its own (`n × n`), its coupling with the adjacent segment
/// (`6 × n`: that segment's rows), its right-hand side and its map `J`.
struct EndBlocks<'a> {
    diag: DMatrix<f64>,
    coupling: DMatrix<f64>,
    rhs: DVector<f64>,
    jacobian: &'a DMatrix<f64>,
}

/// The step's symmetric positive-definite block-tridiagonal system along
/// `[end 1, segments, end 2]`: the segments' blocks fixed-size, `sub[i]` coupling segment
/// `i + 1` with segment `i`.
struct Chain<'a> {
    diag: Vec<Matrix6<f64>>,
    sub: Vec<Matrix6<f64>>,
    rhs: Vec<Vector6<f64>>,
    ends: [Option<EndBlocks<'a>>; 2],
}

impl<'a> Chain<'a> {
    /// Zero joint terms: the attached ends' mass and own forces (times `h`) in place.
    fn new(n: usize, ends: &[End<'a>; 2], h: f64) -> Self {
        let end = |e: &End<'a>| match e {
            End::Attached {
                mass,
                force,
                jacobian,
                ..
            } => Some(EndBlocks {
                diag: (*mass).clone(),
                coupling: DMatrix::zeros(6, mass.nrows()),
                rhs: *force * h,
                jacobian,
            }),
            _ => None,
        };
        Self {
            diag: vec![Matrix6::zeros(); n],
            sub: vec![Matrix6::zeros(); n.saturating_sub(1)],
            rhs: vec![Vector6::zeros(); n],
            ends: [end(&ends[0]), end(&ends[1])],
        }
    }

    /// Block Cholesky elimination in chain order, then back-substitution: the segments' `Δν`
    /// and the attached ends' `Δu`.
    fn solve(mut self) -> (Vec<Vector6<f64>>, [Option<DVector<f64>>; 2]) {
        let n = self.diag.len();
        let nan6 = || Matrix6::from_element(f64::NAN);
        let chol_dyn = |m: &DMatrix<f64>| {
            m.clone().cholesky().unwrap_or_else(|| {
                nalgebra::Cholesky::new_unchecked(DMatrix::from_element(
                    m.nrows(),
                    m.ncols(),
                    f64::NAN,
                ))
            })
        };
        // End 1 into segment 0.
        let first = self.ends[0].as_ref().map(|e| {
            let c = chol_dyn(&e.diag);
            let ct = e.coupling.transpose();
            let x = c.solve(&ct);
            let y = c.solve(&e.rhs);
            (c, x, y)
        });
        if let (Some((_, x, y)), Some(e)) = (&first, &self.ends[0]) {
            let update = &e.coupling * x;
            self.diag[0] -= Matrix6::from_column_slice(update.as_slice());
            self.rhs[0] -= Vector6::from_column_slice((&e.coupling * y).as_slice());
        }
        // Along the segments.
        let mut factors: Vec<nalgebra::Cholesky<f64, nalgebra::Const<6>>> = Vec::with_capacity(n);
        for i in 0..n {
            if i > 0 {
                let f = &factors[i - 1];
                let s = self.sub[i - 1];
                let x = f.solve(&s.transpose());
                self.diag[i] -= s * x;
                let y = f.solve(&self.rhs[i - 1]);
                self.rhs[i] -= s * y;
            }
            factors.push(
                self.diag[i]
                    .cholesky()
                    .unwrap_or_else(|| nalgebra::Cholesky::new_unchecked(nan6())),
            );
        }
        // Segment N − 1 into end 2.
        let last = self.ends[1].as_mut().map(|e| {
            let f = &factors[n - 1];
            let x = f.solve(&Matrix6::identity());
            let x = DMatrix::from_column_slice(6, 6, x.as_slice());
            let cx = e.coupling.tr_mul(&x);
            e.diag -= &cx * &e.coupling;
            let r = DVector::from_column_slice(self.rhs[n - 1].as_slice());
            e.rhs -= &cx * r;
            let c = chol_dyn(&e.diag);
            c.solve(&e.rhs)
        });
        // Back-substitution.
        let mut dv = vec![Vector6::zeros(); n];
        for i in (0..n).rev() {
            let mut r = self.rhs[i];
            if i + 1 < n {
                r -= self.sub[i].transpose() * dv[i + 1];
            } else if let (Some(x), Some(e)) = (&last, &self.ends[1]) {
                r -= Vector6::from_column_slice((&e.coupling * x).as_slice());
            }
            dv[i] = factors[i].solve(&r);
        }
        let first = first.map(|(c, _, _)| {
            let e = self.ends[0].as_ref().expect("attached");
            let r = &e.rhs
                - e.coupling
                    .tr_mul(&DVector::from_column_slice(dv[0].as_slice()));
            c.solve(&r)
        });
        (dv, [first, last])
    }
}

/// The segments' state as a vector, for linearisations: per segment `[p; r; v; ω]` (12), `r`
/// the rotation vector of the segment's rotation relative to the beam's rest frame (W).
impl BeamBody {
    /// Length of [`BeamBody::state`].
    pub fn state_len(&self) -> usize {
        12 * self.poses.len()
    }

    pub fn state(&self) -> DVector<f64> {
        let mut x = DVector::zeros(self.state_len());
        for (i, (p, t)) in self.poses.iter().zip(&self.twists).enumerate() {
            let r = (p.rotation * self.rest_rotation.inverse()).scaled_axis();
            x.fixed_rows_mut::<3>(12 * i)
                .copy_from(&p.translation.vector);
            x.fixed_rows_mut::<3>(12 * i + 3).copy_from(&r);
            x.fixed_rows_mut::<6>(12 * i + 6).copy_from(t);
        }
        x
    }

    /// Puts the segments at `x` (the layout of [`BeamBody::state`]; length checked by the
    /// caller).
    pub fn set_state(&mut self, x: &[f64]) {
        for i in 0..self.poses.len() {
            let v = |k: usize| Vector3::new(x[12 * i + k], x[12 * i + k + 1], x[12 * i + k + 2]);
            self.poses[i] = Isometry3::from_parts(
                v(0).into(),
                UnitQuaternion::from_scaled_axis(v(3)) * self.rest_rotation,
            );
            self.twists[i] = Vector6::from_column_slice(&x[12 * i + 6..12 * i + 12]);
        }
    }

    /// Brings the segments to rest in static equilibrium between end effectors held at `x1`,
    /// `x2`: backward-Euler steps of one second with the grasps fixed (each one a damped Newton
    /// step of the statics), until the segments move less than 1e-12 m / rad in a step.
    /// Returns the last step's largest move.
    pub fn settle(&mut self, x1: &Isometry3<f64>, x2: &Isometry3<f64>) -> f64 {
        let theta = std::mem::replace(&mut self.theta, 1.0);
        let zero = Vector6::zeros();
        let mut moved = f64::INFINITY;
        for _ in 0..200 {
            let before = self.state();
            let mut ends = [
                End::Prescribed {
                    pose: *x1,
                    twist: zero,
                },
                End::Prescribed {
                    pose: *x2,
                    twist: zero,
                },
            ];
            self.step(&mut ends, 1.0);
            self.twists.iter_mut().for_each(|t| *t = Vector6::zeros());
            moved = (self.state() - before).amax();
            if moved < 1e-12 {
                break;
            }
        }
        self.theta = theta;
        moved
    }
}
