//! The helix of a helical mesh (`[[mesh]] helix_angle_deg`, `hand`; a planetary stage's meshes,
//! `sun_planet.helix_angle_deg`, `sun.hand`): a leaf of the train's modules, which the record
//! and the planetary stages both take.

/// The helix of a helical mesh: the helix angle `beta` at the pitch cylinder
/// (degrees, `0 <= beta < 60`; 0 the helical equations at a spur geometry, which give the
/// spur mesh's results bit for bit) and the hand of gear a (gear b has the other hand;
/// `right`: the normal line of action's axial component is `-sin(beta_b)`, gear a's
/// axial force `+F sin(beta_b)` along z at a positive mesh force, in the model's frame
/// where gear a turns counter-clockwise seen from +z). The mesh's `pressure_angle_deg` is the
/// transverse pressure angle `alpha_t` and its `km`, `cm`, `b`, `em`, `er`, `te_cos`, `te_sin`
/// act along the normal line of action.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Helix {
    pub angle_deg: f64,
    pub right: bool,
}

impl Helix {
    /// The base helix angle `beta_b` (rad) at the transverse pressure angle `alpha_t`
    /// (degrees): `tan(beta_b) = tan(beta) cos(alpha_t)`.
    pub fn base_angle(&self, alpha_t_deg: f64) -> f64 {
        (self.angle_deg.to_radians().tan() * alpha_t_deg.to_radians().cos()).atan()
    }

    /// The most helix angle allowed (degrees).
    pub const MAX_DEG: f64 = 60.0;
}
