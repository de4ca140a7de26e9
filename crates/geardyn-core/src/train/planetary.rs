//! Planetary stages: the lumped planar model of Lin & Parker (1999, J. Vib.
//! Acoust. 121, 316-321), with the carrier-rotation (gyroscopic and
//! centripetal) terms left out: its linear part assembled into the train's
//! mass and stiffness (modal analysis) and, from the same element rows, its
//! nonlinear part in the train's right-hand side (each sun-planet and
//! ring-planet mesh a backlash mesh with its own time-varying stiffness and
//! transmission error, delayed by its mesh phase; docs/systems.md,
//! "Planetary stages").
//!
//! Each stage has a sun, a ring, a carrier and `N` planets, three DOFs each:
//! the central members `x, y, th` (fixed frame), each planet `radial`,
//! `tangential` (its centre's displacement along and across the carrier
//! radius at its angle `psi_n`) and `th`. Every rotation is counted in one
//! sense for the whole stage (the sense the carrier turns in); Lin & Parker's
//! rotational coordinate is `u = r th` (`r` the base radius, for the carrier
//! the radius of the planet centres), which changes the coordinates of the
//! eigenproblem but not its frequencies.
//!
//! The deflections (line-of-action directions `d = (-sin p, cos p)`):
//! - sun-planet `n`, `p = psi_n - alpha_s`: `delta = d . (p_s - p_n) + r_s th_s + r_p th_n`;
//! - ring-planet `n`, `p = psi_n + alpha_r`: `delta = d . (p_r - p_n) + r_r th_r - r_p th_n`;
//! - planet bearing `n`: radial `e_r . p_c - radial_n`, tangential
//!   `e_t . p_c + r_c th_c - tangential_n` (`e_r = (cos psi_n, sin psi_n)`, `e_t = (-sin psi_n, cos psi_n)`);
//! with `p_n = radial_n e_r + tangential_n e_t`. Each element's stiffness is
//! `k G G^T` over the gradient `G` of its deflection; the supports of the
//! central members are springs `kx, ky` on `x, y` and `kt` (N m/rad) on `th`.

use super::checks::{check_stiffness_shape, invalid, non_negative, positive};
use super::ratio::Ratio;
use crate::error::Result;
use crate::models::{MeshDamping, StiffnessShape};
use std::f64::consts::PI;

/// A central member (sun, ring or carrier) of a stage.
#[derive(Clone, Debug, PartialEq)]
pub struct Central {
    pub mass: f64,
    /// Polar moment of inertia (kg m^2).
    pub j: f64,
    /// Base radius (sun, ring) or radius of the planet centres (carrier), m.
    pub radius: f64,
    /// Tooth count (0 for the carrier).
    pub teeth: u32,
    /// Support stiffness: lateral (N/m) and torsional to ground (N m/rad).
    pub kx: f64,
    pub ky: f64,
    pub kt: f64,
    pub cx: f64,
    pub cy: f64,
    pub ct: f64,
}

/// The planets of a stage (all alike).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanetSpec {
    pub mass: f64,
    pub j: f64,
    pub base_radius: f64,
    pub teeth: u32,
    /// Planet bearing stiffness to the carrier, radial and tangential (N/m).
    pub kr: f64,
    pub kt: f64,
    pub cr: f64,
    pub ct: f64,
}

/// The axial and tilting support of a central member of a spatial stage (fixed frame): `kz`
/// (N/m) on `z`, `krx`, `kry` (N m/rad) on the tilts `rx`, `ry`, their dampings, and the
/// diametral moment of inertia `id` (kg m^2) on the tilts.
#[derive(Clone, Debug, PartialEq)]
pub struct AxialSupport {
    pub kz: f64,
    pub krx: f64,
    pub kry: f64,
    pub cz: f64,
    pub crx: f64,
    pub cry: f64,
    pub id: f64,
}

/// The planet bearings' axial and tilting stiffness on the carrier of a spatial stage: `kz`
/// (N/m) between the pin and the planet along z, `ktilt` (N m/rad) on the planet's tilts
/// about `e_r` and `e_t` relative to the carrier's, their dampings; `id` the planet's
/// diametral moment of inertia (kg m^2).
#[derive(Clone, Debug, PartialEq)]
pub struct PlanetAxial {
    pub kz: f64,
    pub ktilt: f64,
    pub cz: f64,
    pub ctilt: f64,
    pub id: f64,
}

/// A spatial stage's axial and tilting supports (docs/model.md, "Helical planetary stages").
#[derive(Clone, Debug, PartialEq)]
pub struct StageSpatial {
    pub sun: AxialSupport,
    pub ring: AxialSupport,
    pub carrier: AxialSupport,
    pub planet: PlanetAxial,
}

impl StageSpatial {
    pub fn central(&self, k: usize) -> &AxialSupport {
        [&self.sun, &self.ring, &self.carrier][k]
    }
}

/// The sun-planet or ring-planet meshes of a stage (all alike but for their
/// mesh phases): the keys of a parallel mesh without gears and orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct StageMesh {
    pub km: f64,
    pub cm: f64,
    pub pressure_angle_deg: f64,
    /// Half backlash (m).
    pub b: f64,
    pub stiffness: StiffnessShape,
    /// Phase of the stiffness pattern (rad) of a mesh at mesh phase 0.
    pub phi_k: f64,
    /// Static transmission error of a mesh at mesh phase 0: `em + er sin(theta)` and the
    /// series `sum_n te_cos[n-1] cos(n theta) + te_sin[n-1] sin(n theta)`, `theta = w_m t + phi_m`
    /// ([`crate::models::StaticTe`]).
    pub em: f64,
    pub er: f64,
    pub phi_m: f64,
    pub te_cos: Vec<f64>,
    pub te_sin: Vec<f64>,
    pub damping: MeshDamping,
    /// A helical mesh (docs/model.md, "Planetary stages"): the helix angle at this mesh's pitch
    /// cylinder and the hand of its member a, the sun (sun-planet) or the ring (ring-planet;
    /// the planets have the sun's other hand, the ring the planets'). None: spur.
    pub helix: Option<StageHelix>,
}

/// The helix of a helical stage mesh: the helix angle at the mesh's pitch cylinder (degrees,
/// `0 <= beta <` [`Helix::MAX_DEG`]) and the hand of its member a (`right`; the sun for the
/// sun-planet mesh, the ring for the ring-planet mesh): a `[[mesh]]`'s helix.
pub use super::helix::Helix as StageHelix;

/// Relative tolerance of the base helix angles of a stage's two meshes against each other
/// (a planet has one base helix, which both its meshes share).
pub const BASE_HELIX_RTOL: f64 = 1e-9;

impl StageMesh {
    /// A mesh of constant stiffness `km`, no backlash, no transmission error, no damping.
    pub fn linear(km: f64, pressure_angle_deg: f64) -> Self {
        Self {
            km,
            cm: 0.0,
            pressure_angle_deg,
            b: 0.0,
            stiffness: StiffnessShape::Constant,
            phi_k: 0.0,
            em: 0.0,
            er: 0.0,
            phi_m: 0.0,
            te_cos: Vec::new(),
            te_sin: Vec::new(),
            damping: MeshDamping::ContactOnly,
            helix: None,
        }
    }

    /// A helical mesh's `(cos(beta_b), n_z)`: the base helix angle `tan(beta_b) = tan(beta)
    /// cos(alpha_t)` at its transverse pressure angle and the axial component of its normal line
    /// of action, `-sin(beta_b)` for a right-hand member a, `+sin(beta_b)` for a left-hand one
    /// (the parallel mesh's convention, [`super::elements::mesh::Helical`]). None: spur.
    pub fn helical(&self) -> Option<(f64, f64)> {
        self.helix.map(|h| {
            let (sb, cb) = h.base_angle(self.pressure_angle_deg).sin_cos();
            (cb, if h.right { -sb } else { sb })
        })
    }

    /// `(phi_k, phi_m)` of the mesh whose stiffness and transmission error are
    /// this pattern delayed by `gamma` mesh periods (`k(t - gamma T_m)`): the
    /// rectangular and table patterns start at `phi_k / w_m` (a delay), the
    /// harmonic and Fourier ones are `cos(w_m t + phi_k)` (an advance), the
    /// transmission error a function of `w_m t + phi_m` (an advance).
    pub fn delayed_phases(&self, gamma: f64) -> (f64, f64) {
        let shift = 2.0 * PI * gamma;
        let phi_k = match self.stiffness {
            StiffnessShape::Harmonic { .. } | StiffnessShape::Fourier { .. } => self.phi_k - shift,
            _ => self.phi_k + shift,
        };
        (phi_k, self.phi_m - shift)
    }
}

/// One planetary stage.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanetarySpec {
    /// Its members are named `NAME_sun`, `NAME_ring`, `NAME_carrier`, `NAME_planetI`.
    pub name: String,
    pub sun: Central,
    pub ring: Central,
    pub carrier: Central,
    pub planet: PlanetSpec,
    /// Angles `psi_n` of the planets on the carrier (rad), one per planet.
    pub angles: Vec<f64>,
    pub sun_planet: StageMesh,
    pub ring_planet: StageMesh,
    /// Sun-ring mesh phase `gamma_rs` (fraction of a mesh period): the delay of
    /// the ring-planet meshes' pattern against the sun-planet meshes' at planet
    /// angle 0 (0 when the description does not fix it).
    pub gamma_rs: f64,
    /// The carrier-rotation (gyroscopic and centripetal) terms: the stage's
    /// translations in the frame turning with the carrier at its nominal speed
    /// ([`super::elements::rotation`]); false: the stationary-carrier model.
    pub carrier_rotation: bool,
    /// The member held at rest (0 sun, 1 ring, 2 carrier: a star stage); None:
    /// the one member with a torsional support `kt > 0`. Another member with
    /// `kt > 0` turns at its nominal speed with that spring on its deviation
    /// (a drive holding its speed, as a carrier turning at a constant speed).
    pub held: Option<usize>,
    /// Position errors of the planet pins `[radial, tangential]` (m, along
    /// `e_r`, `e_t` of each planet), one per planet or empty (none).
    pub pin_errors: Vec<[f64; 2]>,
    /// Tooth-spacing errors `[sun-planet, ring-planet]` of each planet's
    /// meshes (m, a constant transmission error added to `em`), one per planet
    /// or empty (none).
    pub spacing_errors: Vec<[f64; 2]>,
    /// A spatial stage (`spatial = true`): every member has `z` and two tilts besides its
    /// planar DOFs, on these supports; None: the planar stage.
    pub spatial: Option<StageSpatial>,
}

/// The central members in the order of their DOFs and of the extended body index.
pub const MEMBERS: [&str; 3] = ["sun", "ring", "carrier"];

impl PlanetarySpec {
    pub fn central(&self, k: usize) -> &Central {
        [&self.sun, &self.ring, &self.carrier][k]
    }

    /// Checks every field (`planetary[i].sun.kx = -1: allowed >= 0`).
    pub fn validate(&self, i: usize) -> Result<()> {
        let w = format!("planetary[{i}]");
        if self.name.is_empty() {
            return Err(invalid(&w, "name", "''", "allowed a non-empty name"));
        }
        for (k, m) in MEMBERS.iter().enumerate() {
            let c = self.central(k);
            let e = format!("{w}.{m}");
            positive(&e, "mass", c.mass)?;
            positive(&e, "J", c.j)?;
            positive(&e, if k == 2 { "radius" } else { "base_radius" }, c.radius)?;
            if k < 2 && c.teeth == 0 {
                return Err(invalid(&e, "teeth", 0, "allowed >= 1"));
            }
            for (f, v) in [("kx", c.kx), ("ky", c.ky), ("kt", c.kt), ("cx", c.cx), ("cy", c.cy), ("ct", c.ct)] {
                non_negative(&e, f, v)?;
            }
            if self.carrier_rotation {
                for (a, b, va, vb) in [("kx", "ky", c.kx, c.ky), ("cx", "cy", c.cx, c.cy)] {
                    if va != vb {
                        return Err(invalid(
                            &e,
                            a,
                            format!("{va} and {b} = {vb} differ"),
                            "with carrier_rotation the supports of sun, ring and carrier must be isotropic (kx = ky, cx = cy)",
                        ));
                    }
                }
            }
        }
        let p = &self.planet;
        let e = format!("{w}.planet");
        positive(&e, "mass", p.mass)?;
        positive(&e, "J", p.j)?;
        positive(&e, "base_radius", p.base_radius)?;
        if p.teeth == 0 {
            return Err(invalid(&e, "teeth", 0, "allowed >= 1"));
        }
        for (f, v) in [("kr", p.kr), ("kt", p.kt), ("cr", p.cr), ("ct", p.ct)] {
            non_negative(&e, f, v)?;
        }
        for (f, m) in [("sun_planet", &self.sun_planet), ("ring_planet", &self.ring_planet)] {
            let e = format!("{w}.{f}");
            positive(&e, "km", m.km)?;
            non_negative(&e, "cm", m.cm)?;
            non_negative(&e, "b", m.b)?;
            if !(m.pressure_angle_deg > 0.0 && m.pressure_angle_deg < 90.0) {
                return Err(invalid(&e, "pressure_angle_deg", m.pressure_angle_deg, "allowed between 0 and 90"));
            }
            for (k, v) in [("phi_k", m.phi_k), ("em", m.em), ("er", m.er), ("phi_m", m.phi_m)] {
                if !v.is_finite() {
                    return Err(invalid(&e, k, v, "allowed a finite number"));
                }
            }
            check_stiffness_shape(&e, &m.stiffness)?;
            if let Some(h) = &m.helix {
                if !(h.angle_deg >= 0.0 && h.angle_deg < StageHelix::MAX_DEG) {
                    return Err(invalid(&e, "helix_angle_deg", h.angle_deg, &format!("allowed from 0 to below {} degrees", StageHelix::MAX_DEG)));
                }
            }
        }
        self.validate_helix(&w)?;
        self.validate_spatial(&w)?;
        if !self.gamma_rs.is_finite() {
            return Err(invalid(&w, "gamma_rs", self.gamma_rs, "allowed a finite fraction of a mesh period"));
        }
        if self.angles.is_empty() {
            return Err(invalid(&w, "planet_angles", "[]", "allowed at least one planet"));
        }
        for (n, a) in self.angles.iter().enumerate() {
            if !a.is_finite() {
                return Err(invalid(&w, &format!("planet_angles[{n}]"), a, "allowed a finite angle"));
            }
        }
        let held: Vec<usize> = (0..3).filter(|&k| self.central(k).kt > 0.0).collect();
        match self.held {
            Some(h) if h > 2 => return Err(invalid(&w, "held", h, "allowed 0 (sun), 1 (ring) or 2 (carrier)")),
            Some(h) if self.central(h).kt <= 0.0 => {
                return Err(invalid(
                    &format!("{w}.{}", MEMBERS[h]),
                    "kt",
                    self.central(h).kt,
                    "allowed > 0 for the held member (its torsional support to ground)",
                ))
            }
            None if held.len() != 1 => {
                return Err(invalid(
                    &w,
                    "kt",
                    format!("held members {:?}", held.iter().map(|&k| MEMBERS[k]).collect::<Vec<_>>()),
                    "allowed exactly one of sun, ring, carrier with a torsional support kt > 0 (the held member: a fixed ring is a large ring.kt), or name the held one (held); a free differential is not supported",
                ))
            }
            _ => {}
        }
        let n = self.angles.len();
        for (f, len, vals) in [
            ("pin_errors", self.pin_errors.len(), self.pin_errors.iter().flatten().copied().collect::<Vec<_>>()),
            ("spacing_errors", self.spacing_errors.len(), self.spacing_errors.iter().flatten().copied().collect()),
        ] {
            if len != 0 && len != n {
                return Err(invalid(&w, f, format!("{len} entries"), &format!("allowed none or one per planet ({n})")));
            }
            if let Some(v) = vals.iter().find(|v| !v.is_finite()) {
                return Err(invalid(&w, f, v, "allowed finite lengths (m)"));
            }
        }
        Ok(())
    }

    /// A spatial stage's supports: every stiffness and damping finite and >= 0, the central
    /// members held axially and in tilt (`kz`, `krx`, `kry` > 0) and the planets on the carrier
    /// (`kz`, `ktilt` > 0), the diametral inertias > 0; no carrier rotation (its terms are
    /// those of the planar stage).
    fn validate_spatial(&self, w: &str) -> Result<()> {
        let Some(sp) = &self.spatial else { return Ok(()) };
        if self.carrier_rotation {
            return Err(invalid(w, "carrier_rotation", "true", "allowed false with spatial = true (the carrier-rotation terms of a spatial stage are not modelled)"));
        }
        for (k, m) in MEMBERS.iter().enumerate() {
            let c = sp.central(k);
            let e = format!("{w}.{m}");
            for (f, v) in [("cz", c.cz), ("crx", c.crx), ("cry", c.cry)] {
                non_negative(&e, f, v)?;
            }
            for (f, v) in [("kz", c.kz), ("krx", c.krx), ("kry", c.kry)] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(invalid(&e, f, v, "allowed > 0 in a spatial stage (each central member held axially and in tilt by its support)"));
                }
            }
            positive(&e, "Id", c.id)?;
        }
        let (p, e) = (&sp.planet, format!("{w}.planet"));
        for (f, v) in [("kz", p.kz), ("ktilt", p.ktilt)] {
            if !(v > 0.0 && v.is_finite()) {
                return Err(invalid(&e, f, v, "allowed > 0 in a spatial stage (each planet held axially and in tilt on its carrier pin)"));
            }
        }
        for (f, v) in [("cz", p.cz), ("ctilt", p.ctilt)] {
            non_negative(&e, f, v)?;
        }
        positive(&e, "Id", p.id)
    }

    /// A helical stage's meshes: both helical or neither, the ring the planets' hand (the
    /// sun's other), one base helix angle (the planets', [`BASE_HELIX_RTOL`]).
    fn validate_helix(&self, w: &str) -> Result<()> {
        match (&self.sun_planet.helix, &self.ring_planet.helix) {
            (None, None) => Ok(()),
            (Some(_), None) | (None, Some(_)) => {
                let (f, other) = if self.sun_planet.helix.is_some() { ("sun_planet", "ring_planet") } else { ("ring_planet", "sun_planet") };
                Err(invalid(&format!("{w}.{other}"), "helix_angle_deg", 0, &format!("allowed > 0 with {w}.{f}.helix_angle_deg > 0 (a planet's two meshes share its helix)")))
            }
            (Some(s), Some(r)) => {
                if s.right == r.right {
                    let hand = if r.right { "right" } else { "left" };
                    return Err(invalid(
                        &format!("{w}.ring_planet"),
                        "hand",
                        format!("'{hand}'"),
                        "allowed the sun's other hand (the planets have the sun's other hand, the ring the planets')",
                    ));
                }
                let (bs, br) = (s.base_angle(self.sun_planet.pressure_angle_deg), r.base_angle(self.ring_planet.pressure_angle_deg));
                if (bs - br).abs() > BASE_HELIX_RTOL * bs.abs() {
                    // the ring-planet helix angle at its pitch cylinder with the sun-planet's base helix
                    let want = (bs.tan() / self.ring_planet.pressure_angle_deg.to_radians().cos()).atan().to_degrees();
                    return Err(invalid(
                        &format!("{w}.ring_planet"),
                        "helix_angle_deg",
                        r.angle_deg,
                        &format!("allowed {want} deg: the helix angle at the ring-planet pitch cylinder of the sun-planet mesh's base helix angle {} deg (a planet has one base helix)", bs.to_degrees()),
                    ));
                }
                Ok(())
            }
        }
    }

    /// The member held at rest (0 sun, 1 ring, 2 carrier): `held`, or the one
    /// member with a torsional support `kt > 0`.
    pub fn held(&self) -> usize {
        self.held.unwrap_or_else(|| (0..3).find(|&k| self.central(k).kt > 0.0).unwrap_or(1))
    }

    /// The sense of a member's rotation coordinate against the stage's
    /// (`+1` but for the ring of a star stage, `-1`): each member is counted in
    /// the sense it turns in, as every body of a train. With the ring or the sun
    /// held the turning members turn in the carrier's sense; with the carrier
    /// held (star) the sun and the ring turn in opposite senses, the stage's
    /// sense is the sun's and the ring's coordinate is counted the other way.
    pub fn sense(&self, k: usize) -> f64 {
        if k == 1 && self.held() == 2 {
            -1.0
        } else {
            1.0
        }
    }

    /// The nominal speed ratios of (sun, ring, carrier), each in its own sense
    /// (non-negative), from the one of the turning members that is known
    /// (`known = (member, ratio)`), by Willis' relation `z_s (w_s - w_c) +
    /// z_r (w_r - w_c) = 0` (stage sense) with the held member at 0: ring held
    /// `w_s = w_c (z_s + z_r) / z_s`, sun held `w_r = w_c (z_s + z_r) / z_r`,
    /// carrier held (star) `w_r = -w_s z_s / z_r` (the ring, counted in its own
    /// sense, at `w_s z_s / z_r`). None on overflow or when `known` is the held member.
    pub fn member_ratios(&self, known: (usize, Ratio)) -> Option<[Ratio; 3]> {
        let (zs, zr) = (self.sun.teeth as u128, self.ring.teeth as u128);
        // each member's speed as `num / den` times a base speed (the carrier's, or the sun's for a star)
        let c: [(u128, u128); 3] = match self.held() {
            1 => [(zs + zr, zs), (0, 1), (1, 1)],
            0 => [(0, 1), (zs + zr, zr), (1, 1)],
            _ => [(1, 1), (zs, zr), (0, 1)],
        };
        let (k, v) = known;
        if c[k].0 == 0 {
            return None;
        }
        let base = v.scaled(c[k].1, c[k].0)?;
        let mut out = [Ratio::ZERO; 3];
        for j in 0..3 {
            out[j] = base.scaled(c[j].0, c[j].1)?;
        }
        Some(out)
    }

    /// The mesh frequency's ratio to the reference speed, `z_s |w_s - w_c| =
    /// z_r |w_r - w_c|`, from the members' ratios: `z_r w_c` (ring held),
    /// `z_s w_c` (sun held), `z_s w_s` (carrier held). None on overflow.
    pub fn mesh_ratio(&self, ratios: &[Ratio; 3]) -> Option<Ratio> {
        match self.held() {
            1 => ratios[2].scaled(self.ring.teeth as u128, 1),
            0 => ratios[2].scaled(self.sun.teeth as u128, 1),
            _ => ratios[0].scaled(self.sun.teeth as u128, 1),
        }
    }

    /// The mesh phases `(gamma_sn, gamma_rn)` of planet `n` (fractions of a
    /// mesh period in [0, 1)): the delay of its sun-planet and ring-planet
    /// meshes' stiffness and transmission error against a planet at angle 0
    /// (Parker & Lin 2004, J. Mech. Des. 126): a sun tooth reaches planet `n`
    /// after the sun turns by `psi_n` relative to the carrier, so with the sun
    /// turning ahead of the carrier (ring or carrier held) `gamma_sn = z_s psi_n
    /// / (2 pi)` and `gamma_rn = -z_r psi_n / (2 pi) + gamma_rs`; with the sun
    /// held the signs of both turn (the relative rotations reverse).
    pub fn mesh_phases(&self, n: usize) -> (f64, f64) {
        let sense = if self.held() == 0 { -1.0 } else { 1.0 };
        let turns = self.angles[n] / (2.0 * PI);
        let frac = |g: f64| g - g.floor();
        (frac(sense * self.sun.teeth as f64 * turns), frac(-sense * self.ring.teeth as f64 * turns + self.gamma_rs))
    }

    /// The constant transmission errors `(e_sp, e_rp)` (m) planet `n`'s pin
    /// error and tooth-spacing errors add to its sun-planet and ring-planet
    /// meshes (`delta = G q - e`): a pin displaced by `eps_r e_r + eps_t e_t`
    /// carries the planet with it, so measured from its pin the planet's
    /// meshes are strained by `-d . eps` (`d` each line of action):
    /// `e_sp = sin(a_s) eps_r + cos(a_s) eps_t`, `e_rp = -sin(a_r) eps_r +
    /// cos(a_r) eps_t`; the spacing errors add as they are. A helical mesh's error is along its
    /// normal line of action: the pin's part times `cos(beta_b)` (its row's transverse part).
    pub fn mesh_errors(&self, n: usize) -> (f64, f64) {
        let [er, et] = self.pin_errors.get(n).copied().unwrap_or([0.0; 2]);
        let [ss, sr] = self.spacing_errors.get(n).copied().unwrap_or([0.0; 2]);
        let (a_s, a_r) = (self.sun_planet.pressure_angle_deg.to_radians(), self.ring_planet.pressure_angle_deg.to_radians());
        let (mut ps, mut pr) = (a_s.sin() * er + a_s.cos() * et, -a_r.sin() * er + a_r.cos() * et);
        if let Some((cb, _)) = self.sun_planet.helical() {
            ps *= cb;
        }
        if let Some((cb, _)) = self.ring_planet.helical() {
            pr *= cb;
        }
        (ps + ss, pr + sr)
    }

    /// Signed speed of the planets in the fixed frame (the stage's sense) from
    /// the members' ratios: `w_c - (w_s - w_c) z_s / z_p`, i.e. `w_c (1 - z_r /
    /// z_p)` (ring held), `w_c (1 + z_s / z_p)` (sun held), `-w_s z_s / z_p`
    /// (carrier held).
    pub fn planet_speed_signed(&self, ratios: &[Ratio; 3]) -> f64 {
        let (zs, zr, zp) = (self.sun.teeth as f64, self.ring.teeth as f64, self.planet.teeth as f64);
        match self.held() {
            2 => -ratios[0].value() * zs / zp,
            h => {
                let ws_rel = if h == 1 { zr / zs } else { -1.0 };
                (1.0 - ws_rel * zs / zp) * ratios[2].value()
            }
        }
    }

    /// Number of position DOFs of the stage: 3 per body.
    pub fn dofs(&self) -> usize {
        if self.spatial.is_some() {
            2 * self.planar_dofs()
        } else {
            self.planar_dofs()
        }
    }

    /// Number of the planar DOFs (Lin & Parker's model): 3 per body, first in the stage.
    pub fn planar_dofs(&self) -> usize {
        3 * (3 + self.angles.len())
    }

    /// The first of member `m`'s axial and tilting DOFs in a spatial stage (after the planar
    /// ones; `m` 0 sun, 1 ring, 2 carrier, `3 + n` planet `n`): `z, rx, ry` of a central
    /// member, `z, tilt_r, tilt_t` of a planet.
    pub fn axial_base(&self, m: usize) -> usize {
        self.planar_dofs() + 3 * m
    }

    /// DOF labels, in order: sun, ring, carrier (`x, y, th`), planets
    /// (`radial, tangential, th`); a spatial stage then sun, ring, carrier (`z, rx, ry`) and
    /// planets (`z, tilt_r, tilt_t`).
    pub fn labels(&self) -> Vec<String> {
        let mut out = Vec::with_capacity(self.dofs());
        let qs: [[&str; 3]; 4] = [["x", "y", "th"], ["radial", "tangential", "th"], ["z", "rx", "ry"], ["z", "tilt_r", "tilt_t"]];
        let blocks = if self.spatial.is_some() { 2 } else { 1 };
        for b in 0..blocks {
            for m in MEMBERS {
                for q in qs[2 * b] {
                    out.push(format!("{}_{m}.{q}", self.name));
                }
            }
            for n in 0..self.angles.len() {
                for q in qs[2 * b + 1] {
                    out.push(format!("{}_planet{n}.{q}", self.name));
                }
            }
        }
        out
    }
}

/// Gradient rows of the stage's elements over its own DOFs (offset 0):
/// `(name, stiffness, damping, rows)`; each element's stiffness is the sum of
/// `k G G^T` over its rows.
pub struct StageElement {
    pub name: String,
    pub kind: ElementKind,
    /// (stiffness, damping, gradient row) per deflection of the element.
    pub rows: Vec<(f64, f64, Vec<f64>)>,
}

/// What a stage element is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementKind {
    /// The supports of a central member (linear springs and dampers).
    Support,
    /// The sun-planet or ring-planet mesh of planet `n` (one row: its deflection).
    SunPlanet(usize),
    RingPlanet(usize),
    /// The bearing of planet `n` on the carrier (radial and tangential rows).
    PlanetBearing(usize),
}

/// The elements of stage `s` (named `planetary[s].sun_planet[n]`, ...).
pub fn stage_elements(p: &PlanetarySpec, s: usize) -> Vec<StageElement> {
    let dim = p.dofs();
    let (sx, rx, cx) = (0, 3, 6);
    let planet = |n: usize| 9 + 3 * n;
    let (a_s, a_r) = (p.sun_planet.pressure_angle_deg.to_radians(), p.ring_planet.pressure_angle_deg.to_radians());
    let (rs, rr, rc, rp) = (p.sun.radius, p.ring.radius, p.carrier.radius, p.planet.base_radius);
    let mut out = Vec::new();
    let row = |entries: &[(usize, f64)]| {
        let mut g = vec![0.0; dim];
        for &(i, v) in entries {
            g[i] += v;
        }
        g
    };
    // the gradient of `u_a - u_b` of a spatial stage's mesh of planet `n` with the central member
    // `k` (sun 0, ring 1) at the pitch point `R_k e_r` (`R = r_b / cos(alpha)` the pitch radii;
    // `side` -1 for the sun, inside the planet, +1 for the ring, outside): the member's `z +
    // R_k (rx sin psi - ry cos psi)` against the planet's `z - side R_p tilt_t` (empty: planar)
    let axial = |k: usize, n: usize, side: f64| -> Vec<(usize, f64)> {
        if p.spatial.is_none() {
            return Vec::new();
        }
        let (m, cos_a) = if k == 0 { (&p.sun_planet, a_s.cos()) } else { (&p.ring_planet, a_r.cos()) };
        debug_assert!(m.pressure_angle_deg.to_radians().cos() == cos_a);
        let (rk, rpk) = (p.central(k).radius / cos_a, rp / cos_a);
        let (sn, cs) = p.angles[n].sin_cos();
        let (c, z) = (p.axial_base(k), p.axial_base(3 + n));
        // the planet's pitch point at side R_p e_r: a tilt about e_t lifts it by -side R_p tilt_t
        vec![(c, 1.0), (c + 1, rk * sn), (c + 2, -rk * cs), (z, -1.0), (z + 2, side * rpk)]
    };
    for (k, m) in MEMBERS.iter().enumerate() {
        let c = p.central(k);
        let o = 3 * k;
        let mut rows = vec![(c.kx, c.cx, row(&[(o, 1.0)])), (c.ky, c.cy, row(&[(o + 1, 1.0)])), (c.kt, c.ct, row(&[(o + 2, 1.0)]))];
        if let Some(sp) = &p.spatial {
            // the axial and tilting supports on z, rx, ry
            let (a, z) = (sp.central(k), p.axial_base(k));
            rows.extend([(a.kz, a.cz, row(&[(z, 1.0)])), (a.krx, a.crx, row(&[(z + 1, 1.0)])), (a.kry, a.cry, row(&[(z + 2, 1.0)]))]);
        }
        out.push(StageElement { name: format!("planetary[{s}].{m}_support"), kind: ElementKind::Support, rows });
    }
    for (n, &psi) in p.angles.iter().enumerate() {
        let q = planet(n);
        let (ps, pr) = (psi - a_s, psi + a_r);
        // sun-planet: d = (-sin ps, cos ps); d . e_r = sin a_s, d . e_t = cos a_s
        out.push(StageElement {
            name: format!("planetary[{s}].sun_planet[{n}]"),
            kind: ElementKind::SunPlanet(n),
            rows: vec![(
                p.sun_planet.km,
                p.sun_planet.cm,
                helical_row(&p.sun_planet, row(&[(sx, -ps.sin()), (sx + 1, ps.cos()), (sx + 2, rs), (q, -a_s.sin()), (q + 1, -a_s.cos()), (q + 2, rp)]), &axial(0, n, -1.0)),
            )],
        });
        // ring-planet: d = (-sin pr, cos pr); d . e_r = -sin a_r, d . e_t = cos a_r
        // (the ring's rotation in its own sense: reversed in a star stage)
        out.push(StageElement {
            name: format!("planetary[{s}].ring_planet[{n}]"),
            kind: ElementKind::RingPlanet(n),
            rows: vec![(
                p.ring_planet.km,
                p.ring_planet.cm,
                helical_row(&p.ring_planet, row(&[(rx, -pr.sin()), (rx + 1, pr.cos()), (rx + 2, p.sense(1) * rr), (q, a_r.sin()), (q + 1, -a_r.cos()), (q + 2, -rp)]), &axial(1, n, 1.0)),
            )],
        });
        let (sn, cs) = psi.sin_cos();
        let mut rows = vec![
            (p.planet.kr, p.planet.cr, row(&[(cx, cs), (cx + 1, sn), (q, -1.0)])),
            (p.planet.kt, p.planet.ct, row(&[(cx, -sn), (cx + 1, cs), (cx + 2, rc), (q + 1, -1.0)])),
        ];
        if let Some(sp) = &p.spatial {
            // the pin's axial displacement z_c + r_c (rx_c sin psi - ry_c cos psi) against the
            // planet's z; the carrier's tilts about e_r, e_t against the planet's
            let (c, z, a) = (p.axial_base(2), p.axial_base(3 + n), &sp.planet);
            rows.extend([
                (a.kz, a.cz, row(&[(c, 1.0), (c + 1, rc * sn), (c + 2, -rc * cs), (z, -1.0)])),
                (a.ktilt, a.ctilt, row(&[(c + 1, cs), (c + 2, sn), (z + 1, -1.0)])),
                (a.ktilt, a.ctilt, row(&[(c + 1, -sn), (c + 2, cs), (z + 2, -1.0)])),
            ]);
        }
        out.push(StageElement { name: format!("planetary[{s}].planet_bearing[{n}]"), kind: ElementKind::PlanetBearing(n), rows });
    }
    out
}

/// A stage mesh's gradient row from its transverse one: the transverse row times
/// `cos(beta_b)` for a helical mesh (its deflection along the normal line of action,
/// `delta = cos(beta_b) delta_t - e`, as a helical [[mesh]] between planar gears), as it is for a spur one.
fn helical_row(m: &StageMesh, mut g: Vec<f64>, axial: &[(usize, f64)]) -> Vec<f64> {
    if let Some((cb, nz)) = m.helical() {
        g.iter_mut().for_each(|v| *v *= cb);
        // a spatial stage's: `n_z (u_a - u_b)` along the normal's axial component
        for &(i, c) in axial {
            g[i] += nz * c;
        }
    }
    g
}

/// The diagonal mass of the stage over its own DOFs: `m, m, J` per body.
pub fn stage_mass(p: &PlanetarySpec) -> Vec<f64> {
    let mut d = Vec::with_capacity(p.dofs());
    for k in 0..3 {
        let c = p.central(k);
        d.extend([c.mass, c.mass, c.j]);
    }
    for _ in &p.angles {
        d.extend([p.planet.mass, p.planet.mass, p.planet.j]);
    }
    // a spatial stage's `m, Id, Id` on `z` and the tilts (no gyroscopic coupling)
    if let Some(sp) = &p.spatial {
        for k in 0..3 {
            d.extend([p.central(k).mass, sp.central(k).id, sp.central(k).id]);
        }
        for _ in &p.angles {
            d.extend([p.planet.mass, sp.planet.id, sp.planet.id]);
        }
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(angles: Vec<f64>) -> PlanetarySpec {
        let (zs, zp, zr) = (20u32, 30u32, 80u32);
        let rp = 0.036;
        let alpha: f64 = 24.6;
        let rs = rp * zs as f64 / zp as f64;
        let rr = rp * zr as f64 / zp as f64;
        let c = |radius: f64, teeth: u32, kt: f64| Central { mass: 1.0, j: 0.01, radius, teeth, kx: 1e8, ky: 1e8, kt, cx: 0.0, cy: 0.0, ct: 0.0 };
        let m = StageMesh::linear(5e8, alpha);
        PlanetarySpec {
            name: "st".into(),
            sun: c(rs, zs, 0.0),
            ring: c(rr, zr, 1e6),
            carrier: c((rs + rp) / alpha.to_radians().cos(), 0, 0.0),
            planet: PlanetSpec { mass: 0.5, j: 1e-3, base_radius: rp, teeth: zp, kr: 1e8, kt: 1e8, cr: 0.0, ct: 0.0 },
            angles,
            sun_planet: m.clone(),
            ring_planet: m,
            gamma_rs: 0.0,
            carrier_rotation: false,
            held: None,
            pin_errors: Vec::new(),
            spacing_errors: Vec::new(),
            spatial: None,
        }
    }

    fn deflections(p: &PlanetarySpec, q: &[f64]) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        for el in stage_elements(p, 0) {
            for (i, (_, _, g)) in el.rows.iter().enumerate().filter(|(_, (k, _, _))| *k > 0.0) {
                out.push((format!("{}#{i}", el.name), g.iter().zip(q).map(|(a, b)| a * b).sum()));
            }
        }
        out
    }

    #[test]
    fn rigid_translation_strains_only_the_supports() {
        let p = spec(vec![0.3, 2.0, 4.1]);
        for (dx, dy) in [(1.0, 0.0), (0.0, 1.0)] {
            let mut q = vec![0.0; p.dofs()];
            for k in 0..3 {
                q[3 * k] = dx;
                q[3 * k + 1] = dy;
            }
            for (n, &psi) in p.angles.iter().enumerate() {
                // the planet centre's displacement in its radial/tangential axes
                q[9 + 3 * n] = dx * psi.cos() + dy * psi.sin();
                q[9 + 3 * n + 1] = -dx * psi.sin() + dy * psi.cos();
            }
            for (name, d) in deflections(&p, &q) {
                if !name.contains("_support") {
                    assert!(d.abs() < 1e-15, "{name}: {d}");
                }
            }
        }
    }

    #[test]
    fn rolling_at_the_willis_speeds_strains_nothing() {
        // ring held, carrier turning by 1 rad: sun (z_s + z_r) / z_s, planets 1 - z_r / z_p
        // (absolute), planet centres moving tangentially by the carrier radius
        let p = spec(vec![0.0, 1.7, 3.1, 4.4]);
        let ratios = p.member_ratios((2, Ratio::ONE)).unwrap();
        assert_eq!(ratios[1], Ratio::ZERO);
        assert_eq!(ratios[0], Ratio::new(100, 20).unwrap());
        let mut q = vec![0.0; p.dofs()];
        q[2] = ratios[0].value();
        q[8] = 1.0;
        for n in 0..p.angles.len() {
            q[9 + 3 * n + 1] = p.carrier.radius;
            q[9 + 3 * n + 2] = 1.0 - 80.0 / 30.0;
        }
        for (name, d) in deflections(&p, &q) {
            assert!(d.abs() < 1e-15, "{name}: {d}");
        }
        assert!((p.planet_speed_signed(&ratios) - (1.0 - 80.0 / 30.0)).abs() < 1e-15);
        assert_eq!(p.mesh_ratio(&ratios), Some(Ratio::new(80, 1).unwrap()));
    }

    #[test]
    fn a_star_stage_rolls_with_the_ring_counted_in_its_own_sense() {
        // carrier held: sun 1, ring z_s / z_r in its own sense (-z_s / z_r in the stage's), planets
        // -z_s / z_p, the planet centres at rest
        let mut p = spec(vec![0.0, 2.1, 4.2]);
        p.ring.kt = 0.0;
        p.carrier.kt = 1e6;
        assert_eq!(p.held(), 2);
        assert_eq!(p.sense(1), -1.0);
        let ratios = p.member_ratios((0, Ratio::ONE)).unwrap();
        assert_eq!(ratios, [Ratio::ONE, Ratio::new(20, 80).unwrap(), Ratio::ZERO]);
        assert_eq!(p.member_ratios((1, ratios[1])).unwrap(), ratios);
        assert_eq!(p.member_ratios((2, Ratio::ZERO)), None);
        assert_eq!(p.mesh_ratio(&ratios), Some(Ratio::new(20, 1).unwrap()));
        assert_eq!(p.planet_speed_signed(&ratios), -20.0 / 30.0);
        let mut q = vec![0.0; p.dofs()];
        q[2] = 1.0;
        q[5] = ratios[1].value();
        for n in 0..p.angles.len() {
            q[9 + 3 * n + 2] = p.planet_speed_signed(&ratios);
        }
        for (name, d) in deflections(&p, &q) {
            assert!(d.abs() < 1e-15, "{name}: {d}");
        }
        // the same rolling with the ring counted in the stage's sense strains every ring-planet mesh
        q[5] = -q[5];
        assert!(deflections(&p, &q).iter().any(|(name, d)| name.contains("ring_planet") && d.abs() > 1e-3));
    }

    #[test]
    fn pin_errors_are_the_mesh_rows_applied_to_the_pin_shift() {
        // the planet's coordinates are measured from its shifted pin: its centre is at q + E in
        // those from the nominal pin (E the shift on its radial/tangential DOFs), so each mesh's
        // deflection is G (q + E) = G q - e with e = -G E, plus the spacing error as it is
        let mut p = spec(vec![0.3, 2.0, 4.1]);
        p.ring_planet.pressure_angle_deg = 21.0;
        p.pin_errors = vec![[0.0; 2], [3e-6, -7e-6], [0.0; 2]];
        p.spacing_errors = vec![[0.0; 2], [0.0; 2], [1e-6, -2e-6]];
        let els = stage_elements(&p, 0);
        for n in 0..3 {
            let mut e = vec![0.0; p.dofs()];
            e[9 + 3 * n] = p.pin_errors[n][0];
            e[9 + 3 * n + 1] = p.pin_errors[n][1];
            let row = |kind: ElementKind| {
                let g = &els.iter().find(|el| el.kind == kind).unwrap().rows[0].2;
                g.iter().zip(&e).map(|(a, b)| a * b).sum::<f64>()
            };
            let (sp, rp) = p.mesh_errors(n);
            let (ss, sr) = (p.spacing_errors[n][0], p.spacing_errors[n][1]);
            // the same sums in another order: equal to round-off (< 1e-20 m of errors of 1e-5 m)
            assert!((sp - (-row(ElementKind::SunPlanet(n)) + ss)).abs() < 1e-20, "{n}: {sp}");
            assert!((rp - (-row(ElementKind::RingPlanet(n)) + sr)).abs() < 1e-20, "{n}: {rp}");
        }
        assert_eq!(spec(vec![0.0, 2.0, 4.0]).mesh_errors(1), (0.0, 0.0));
        // a helical stage's rows and pin errors along the normal line: both times cos(beta_b)
        let spur = p.clone();
        p.sun_planet.helix = Some(StageHelix { angle_deg: 20.0, right: true });
        let bb = (20f64.to_radians().tan() * 24.6f64.to_radians().cos()).atan();
        let want = (bb.tan() / 21f64.to_radians().cos()).atan().to_degrees();
        p.ring_planet.helix = Some(StageHelix { angle_deg: want, right: false });
        p.validate(0).unwrap();
        let els = stage_elements(&p, 0);
        for n in 0..3 {
            let mut e = vec![0.0; p.dofs()];
            e[9 + 3 * n] = p.pin_errors[n][0];
            e[9 + 3 * n + 1] = p.pin_errors[n][1];
            let (sp, rp) = p.mesh_errors(n);
            let (sp0, rp0) = spur.mesh_errors(n);
            let (ss, sr) = (p.spacing_errors[n][0], p.spacing_errors[n][1]);
            let dot = |kind: ElementKind| els.iter().find(|el| el.kind == kind).unwrap().rows[0].2.iter().zip(&e).map(|(a, b)| a * b).sum::<f64>();
            // measured: equal to 1e-21 m (round-off of the sums)
            assert!((sp - (-dot(ElementKind::SunPlanet(n)) + ss)).abs() < 1e-20, "{n}: {sp}");
            assert!((rp - (-dot(ElementKind::RingPlanet(n)) + sr)).abs() < 1e-20, "{n}: {rp}");
            assert!(((sp - ss) - bb.cos() * (sp0 - ss)).abs() < 1e-20 && ((rp - sr) - bb.cos() * (rp0 - sr)).abs() < 1e-20);
        }
    }

    #[test]
    fn a_helical_stage_is_checked() {
        let mut p = spec(vec![0.0, 2.0, 4.0]);
        p.sun_planet.helix = Some(StageHelix { angle_deg: 15.0, right: true });
        let e = p.validate(0).unwrap_err().to_string();
        assert!(e.contains("planetary[0].ring_planet.helix_angle_deg") && e.contains("share its helix"), "{e}");
        p.ring_planet.helix = Some(StageHelix { angle_deg: 15.0, right: true });
        let e = p.validate(0).unwrap_err().to_string();
        assert!(e.contains("planetary[0].ring_planet.hand") && e.contains("the sun's other hand"), "{e}");
        p.ring_planet.helix = Some(StageHelix { angle_deg: 15.0, right: false });
        p.validate(0).unwrap();
        // the ring-planet pressure angle differs: 15 deg there is another base helix
        p.ring_planet.pressure_angle_deg = 21.0;
        let e = p.validate(0).unwrap_err().to_string();
        let bb = (15f64.to_radians().tan() * 24.6f64.to_radians().cos()).atan();
        let want = (bb.tan() / 21f64.to_radians().cos()).atan().to_degrees();
        assert!(e.contains(&format!("allowed {want} deg")), "{e}");
        p.ring_planet.helix = Some(StageHelix { angle_deg: want, right: false });
        p.validate(0).unwrap();
        p.sun_planet.helix = Some(StageHelix { angle_deg: 60.0, right: true });
        assert!(p.validate(0).unwrap_err().to_string().contains("planetary[0].sun_planet.helix_angle_deg"));
    }

    #[test]
    fn held_members_and_errors_are_checked() {
        let mut p = spec(vec![0.0, 2.0, 4.0]);
        p.carrier.kt = 1e6;
        let e = p.validate(0).unwrap_err().to_string();
        assert!(e.contains("name the held one"), "{e}");
        p.held = Some(1);
        p.validate(0).unwrap();
        p.held = Some(0);
        assert!(p.validate(0).unwrap_err().to_string().contains("planetary[0].sun.kt"));
        p.held = Some(1);
        p.pin_errors = vec![[0.0; 2]; 2];
        assert!(p.validate(0).unwrap_err().to_string().contains("pin_errors"));
    }
}
