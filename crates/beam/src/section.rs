//! Materials, cross-sections and the pieces a beam is made of, with the section constants of
//! beam theory (area, second moments, torsion constant, Timoshenko shear coefficient).
//!
//! Section axes: the beam axis is `x`; `width` runs along the section's `y`, `height` along
//! its `z`. `I_y = ∫ z² dA` resists bending in the `x–z` plane (deflection along `z`).

/// An isotropic linear-elastic material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub young: f64,
    /// Shear modulus G, Pa.
    pub shear: f64,
    /// Density ρ, kg/m³.
    pub density: f64,
}

impl Material {
    /// Phosphor bronze (CuSn8, handbook values): E = 110 GPa, G = 41 GPa, ρ = 8800 kg/m³.
    pub const BRONZE: Material = Material {
        young: 110e9,
        shear: 41e9,
        density: 8800.0,
    };
    /// Aluminium alloy 6082-T6 (handbook values): E = 70 GPa, G = 26 GPa, ρ = 2700 kg/m³.
    pub const ALUMINIUM: Material = Material {
        young: 70e9,
        shear: 26e9,
        density: 2700.0,
    };

    /// Poisson's ratio `ν = E / 2G − 1`.
    pub fn poisson(&self) -> f64 {
        self.young / (2.0 * self.shear) - 1.0
    }
}

/// A solid cross-section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Section {
    /// `width` along `y` by `height` along `z`, m.
    Rectangle { width: f64, height: f64 },
    /// Diameter, m.
    Circle { diameter: f64 },
}

impl Section {
    /// Area A, m².
    pub fn area(&self) -> f64 {
        match *self {
            Section::Rectangle { width, height } => width * height,
            Section::Circle { diameter } => std::f64::consts::PI * diameter * diameter / 4.0,
        }
    }

    /// Second moments `[I_y, I_z]` (`I_y = ∫ z² dA`), m⁴.
    pub fn second_moments(&self) -> [f64; 2] {
        match *self {
            Section::Rectangle { width, height } => {
                [width * height.powi(3) / 12.0, height * width.powi(3) / 12.0]
            }
            Section::Circle { diameter } => {
                let i = std::f64::consts::PI * diameter.powi(4) / 64.0;
                [i, i]
            }
        }
    }

    /// Polar moment `I_p = I_y + I_z`, m⁴ (the segments' rotary inertia about `x`).
    pub fn polar_moment(&self) -> f64 {
        let [iy, iz] = self.second_moments();
        iy + iz
    }

    /// Saint-Venant torsion constant J, m⁴: `π d⁴/32` for a circle; for a rectangle `a ≥ b`,
    /// `a b³ (1/3 − 0.21 (b/a)(1 − b⁴/12a⁴))` (Roark, table 10.7, within 4 % of the series).
    pub fn torsion_constant(&self) -> f64 {
        match *self {
            Section::Rectangle { width, height } => {
                let (a, b) = (width.max(height), width.min(height));
                a * b.powi(3)
                    * (1.0 / 3.0 - 0.21 * (b / a) * (1.0 - b.powi(4) / (12.0 * a.powi(4))))
            }
            Section::Circle { diameter } => std::f64::consts::PI * diameter.powi(4) / 32.0,
        }
    }

    /// Timoshenko shear coefficient κ (Cowper 1966): `10(1+ν)/(12+11ν)` for a rectangle,
    /// `6(1+ν)/(7+6ν)` for a circle.
    pub fn shear_coefficient(&self, poisson: f64) -> f64 {
        let nu = poisson;
        match self {
            Section::Rectangle { .. } => 10.0 * (1.0 + nu) / (12.0 + 11.0 * nu),
            Section::Circle { .. } => 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu),
        }
    }

    /// Every dimension positive and finite.
    pub fn is_valid(&self) -> bool {
        let ok = |v: f64| v > 0.0 && v.is_finite();
        match *self {
            Section::Rectangle { width, height } => ok(width) && ok(height),
            Section::Circle { diameter } => ok(diameter),
        }
    }
}

/// A length of uniform beam: one section of one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piece {
    /// m; `None` for the one piece that fills the rest of the grasp distance.
    pub length: Option<f64>,
    pub section: Section,
    pub material: Material,
}

/// Per-length constants of a piece: the stiffnesses of beam theory and the inertia.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Rigidities {
    /// The section they come from (for drawing).
    pub section: Section,
    /// `[EA, κGA, κGA, GJ, EI_y, EI_z]`: axial, the two shears, torsion, the two bendings.
    pub stiffness: [f64; 6],
    /// ρA, kg/m.
    pub mass: f64,
    /// `[ρ I_p, ρ I_y, ρ I_z]`, kg·m (rotary inertia per length about `x`, `y`, `z`).
    pub rotary: [f64; 3],
}

impl Piece {
    pub(crate) fn rigidities(&self) -> Rigidities {
        let (s, m) = (&self.section, &self.material);
        let a = s.area();
        let [iy, iz] = s.second_moments();
        let kga = s.shear_coefficient(m.poisson()) * m.shear * a;
        Rigidities {
            section: self.section,
            stiffness: [
                m.young * a,
                kga,
                kga,
                m.shear * s.torsion_constant(),
                m.young * iy,
                m.young * iz,
            ],
            mass: m.density * a,
            rotary: [m.density * s.polar_moment(), m.density * iy, m.density * iz],
        }
    }
}
