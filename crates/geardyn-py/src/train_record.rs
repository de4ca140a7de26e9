//! The record of a gear train (docs/systems.md, "The assembled record") read
//! from a Python dict into the core's [`TrainRecord`]; the values are checked
//! by the core (`Train::new`), only their types here.

use geardyn_core::models::{Interpolation, MeshDamping, SeriesSpec, StiffnessShape};
use geardyn_core::rotor::{BeamOptions, Material, Section};
use geardyn_core::train::record::{BeamReduction, BeamSpec, DefectRace, Helix, Rolling, RollingDefect, RollingKind, RotatingRing, Senses};
use geardyn_core::train::{Bearing, Body, BodyKind, Central, MeshSpec, PlanetSpec, PlanetarySpec, Shaft, StageMesh, TorqueLaw, TorqueSpec, TrainRecord};
use geardyn_core::train::planetary::{AxialSupport, PlanetAxial, StageHelix, StageSpatial};
use geardyn_core::train::support_record::{CouplingSpec, LinearCoefficients, SpeedTable, TABLE_KEYS};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// One element of a list: its dict and its name (`meshes[0]`).
struct Elem<'py> {
    d: Bound<'py, PyDict>,
    name: String,
}

fn bad(name: &str, key: &str, what: &str) -> PyErr {
    crate::parameter_error(format!("record field '{name}{}{key}' {what}", if name.is_empty() { "" } else { "." }))
}

impl<'py> Elem<'py> {
    fn item(&self, key: &str) -> PyResult<Bound<'py, PyAny>> {
        self.d.get_item(key)?.ok_or_else(|| bad(&self.name, key, "is missing"))
    }
    /// The value at `key` where the record gives one (absent or None: no value).
    fn given(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        Ok(self.d.get_item(key)?.filter(|v| !v.is_none()))
    }
    /// The value at `key` as a `T`; missing: "is missing", of another type: `what`.
    fn read<T: FromPyObjectOwned<'py>>(&self, key: &str, what: &str) -> PyResult<T> {
        self.item(key)?.extract::<T>().map_err(|_| bad(&self.name, key, what))
    }
    /// The value at `key` as a `T` where the record gives one; of another type: `what`.
    fn read_opt<T: FromPyObjectOwned<'py>>(&self, key: &str, what: &str) -> PyResult<Option<T>> {
        self.given(key)?.map(|v| v.extract::<T>().map_err(|_| bad(&self.name, key, what))).transpose()
    }
    /// The dict at `key` (missing: "is missing", not a dict: `what`), named `NAME.key`.
    fn dict(&self, key: &str, what: &str) -> PyResult<Elem<'py>> {
        self.sub(key, self.item(key)?, what)
    }
    /// The dict at `key` where the record gives one (not a dict: `what`), named `NAME.key`.
    fn dict_opt(&self, key: &str, what: &str) -> PyResult<Option<Elem<'py>>> {
        self.given(key)?.map(|v| self.sub(key, v, what)).transpose()
    }
    fn sub(&self, key: &str, v: Bound<'py, PyAny>, what: &str) -> PyResult<Elem<'py>> {
        let d = v.cast::<PyDict>().map_err(|_| bad(&self.name, key, what))?.clone();
        Ok(Elem { d, name: if self.name.is_empty() { key.to_string() } else { format!("{}.{key}", self.name) } })
    }
    fn f64(&self, key: &str) -> PyResult<f64> {
        self.read(key, "must be a number")
    }
    fn f64_or(&self, key: &str, default: f64) -> PyResult<f64> {
        Ok(self.read_opt(key, "must be a number")?.unwrap_or(default))
    }
    fn int(&self, key: &str) -> PyResult<i64> {
        self.read(key, "must be an integer")
    }
    fn index(&self, key: &str) -> PyResult<usize> {
        let v = self.int(key)?;
        usize::try_from(v).map_err(|_| bad(&self.name, key, &format!("= {v}: allowed a body index >= 0")))
    }
    fn bool(&self, key: &str) -> PyResult<bool> {
        self.read(key, "must be true or false")
    }
    fn bool_or(&self, key: &str, default: bool) -> PyResult<bool> {
        Ok(self.read_opt(key, "must be true or false")?.unwrap_or(default))
    }
    fn str(&self, key: &str) -> PyResult<String> {
        self.read(key, "must be a string")
    }
    fn vec(&self, key: &str) -> PyResult<Vec<f64>> {
        Ok(self.read_opt(key, "must be a list of numbers")?.unwrap_or_default())
    }
}

/// A torque's speed law: `law` ("harmonic" when absent, "linear" with `slope`, "quadratic").
fn torque_law(e: &Elem) -> PyResult<TorqueLaw> {
    match e.given("law")? {
        None => Ok(TorqueLaw::Harmonic),
        Some(_) => match e.str("law")?.as_str() {
            "harmonic" => Ok(TorqueLaw::Harmonic),
            "linear" => Ok(TorqueLaw::Linear { slope: e.f64("slope")? }),
            "quadratic" => Ok(TorqueLaw::Quadratic),
            "speed" => Ok(TorqueLaw::Speed { ripple: e.f64("ripple")? }),
            other => Err(bad(&e.name, "law", &format!("= '{other}': allowed 'harmonic', 'linear', 'quadratic', 'speed'"))),
        },
    }
}

/// `TYPE { .. }` with its fields in the order written (so the first bad one is the one named):
/// `field = value` as given, a bare `field` read by `elem.READER("field", ARGS..)?` from the
/// record's key of the field's name.
macro_rules! keyed {
    ($ty:ident, $e:ident.$read:ident $args:tt, { $($f:ident $(= $v:expr)?),* $(,)? }) => {
        $ty { $($f: keyed!(@value $e.$read $args, $f $(= $v)?)),* }
    };
    (@value $e:ident.$read:ident $args:tt, $f:ident = $v:expr) => {
        $v
    };
    (@value $e:ident.$read:ident ($($a:expr),*), $f:ident) => {
        $e.$read(stringify!($f) $(, $a)*)?
    };
}

fn list<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Vec<Elem<'py>>> {
    let Some(v) = d.get_item(key)? else {
        return Ok(Vec::new());
    };
    let l = v.cast::<PyList>().map_err(|_| bad("", key, "must be a list of dicts"))?;
    l.iter()
        .enumerate()
        .map(|(i, e)| {
            let name = format!("{key}[{i}]");
            let d = e.cast::<PyDict>().map_err(|_| bad("", &name, "must be a dict"))?.clone();
            Ok(Elem { d, name })
        })
        .collect()
}

fn body(e: &Elem) -> PyResult<Body> {
    let kind = match e.str("kind")?.as_str() {
        "gear" => BodyKind::Gear,
        "rotor" => BodyKind::Rotor,
        other => return Err(bad(&e.name, "kind", &format!("= '{other}': allowed 'gear', 'rotor'"))),
    };
    let teeth = e.int("teeth")?;
    Ok(Body {
        name: e.str("name")?,
        kind,
        j: e.f64("J")?,
        lateral: e.bool("lateral")?,
        mass: e.f64_or("mass", 0.0)?,
        base_radius: e.f64_or("base_radius", 0.0)?,
        teeth: u32::try_from(teeth).map_err(|_| bad(&e.name, "teeth", &format!("= {teeth}: allowed an integer >= 0")))?,
        rho: e.f64_or("rho", 0.0)?,
        rho_phase: e.f64_or("rho_phase", 0.0)?,
        spatial: if e.bool_or("spatial", false)? { Some(e.f64("Id")?) } else { None },
    })
}

/// The stiffness shape and damping law of a mesh or stage mesh.
fn shape_and_damping(e: &Elem) -> PyResult<(StiffnessShape, MeshDamping)> {
    let stiffness = match e.str("stiffness")?.as_str() {
        "rectangular" => StiffnessShape::Rectangular { eps: e.f64("eps")?, kd_ks: e.f64("kd_ks")? },
        "harmonic" => StiffnessShape::Harmonic { amplitude: e.f64("k_amp")? },
        "fourier" => StiffnessShape::Fourier { cos: e.vec("k_cos")?, sin: e.vec("k_sin")? },
        "constant" => StiffnessShape::Constant,
        "table" => {
            let periods = e.int("k_table_periods")?;
            let periods = u32::try_from(periods).map_err(|_| bad(&e.name, "k_table_periods", &format!("= {periods}: allowed an integer >= 1")))?;
            let cubic = match e.str("k_table_interp")?.as_str() {
                "cubic" => true,
                "linear" => false,
                other => return Err(bad(&e.name, "k_table_interp", &format!("= '{other}': allowed 'cubic', 'linear'"))),
            };
            StiffnessShape::Table { pos: e.vec("k_table_pos")?, values: e.vec("k_table")?, periods, cubic }
        }
        other => return Err(bad(&e.name, "stiffness", &format!("= '{other}': allowed 'rectangular', 'harmonic', 'fourier', 'constant', 'table'"))),
    };
    let damping = match e.str("damping")?.as_str() {
        "contact" => MeshDamping::ContactOnly,
        "always" => MeshDamping::Always,
        other => return Err(bad(&e.name, "damping", &format!("= '{other}': allowed 'contact', 'always'"))),
    };
    Ok((stiffness, damping))
}

fn mesh(e: &Elem) -> PyResult<MeshSpec> {
    let (stiffness, damping) = shape_and_damping(e)?;
    Ok(MeshSpec {
        gear_a: e.index("gear_a")?,
        gear_b: e.index("gear_b")?,
        km: e.f64("km")?,
        cm: e.f64("cm")?,
        b: e.f64("b")?,
        pressure_angle_deg: e.f64("pressure_angle_deg")?,
        orientation_deg: e.f64_or("orientation_deg", 0.0)?,
        stiffness,
        phi_k: e.f64_or("phi_k", 0.0)?,
        em: e.f64_or("em", 0.0)?,
        er: e.f64_or("er", 0.0)?,
        phi_m: e.f64_or("phi_m", 0.0)?,
        te_cos: e.vec("te_cos")?,
        te_sin: e.vec("te_sin")?,
        damping,
        helix: helix(e)?,
    })
}

/// A helical mesh's helix: `helix_angle_deg` (absent or 0: spur) and `hand` of gear a ('left', 'right').
fn helix(e: &Elem) -> PyResult<Option<Helix>> {
    let angle_deg = e.f64_or("helix_angle_deg", 0.0)?;
    if angle_deg == 0.0 {
        return Ok(None);
    }
    let right = match e.str("hand")?.as_str() {
        "right" => true,
        "left" => false,
        other => return Err(bad(&e.name, "hand", &format!("= '{other}': allowed 'left', 'right' (the hand of gear a)"))),
    };
    Ok(Some(Helix { angle_deg, right }))
}

fn table<'py>(e: &Elem<'py>, key: &str) -> PyResult<Elem<'py>> {
    e.dict(key, "must be a dict")
}

fn teeth(e: &Elem) -> PyResult<u32> {
    let t = e.int("teeth")?;
    u32::try_from(t).map_err(|_| bad(&e.name, "teeth", &format!("= {t}: allowed an integer >= 0")))
}

fn central(e: &Elem, key: &str, radius: &str) -> PyResult<Central> {
    let c = table(e, key)?;
    Ok(Central {
        mass: c.f64("mass")?,
        j: c.f64("J")?,
        radius: c.f64(radius)?,
        teeth: if radius == "radius" { 0 } else { teeth(&c)? },
        kx: c.f64("kx")?,
        ky: c.f64("ky")?,
        kt: c.f64("kt")?,
        cx: c.f64_or("cx", 0.0)?,
        cy: c.f64_or("cy", 0.0)?,
        ct: c.f64_or("ct", 0.0)?,
    })
}

fn stage_mesh(e: &Elem, key: &str) -> PyResult<StageMesh> {
    let m = table(e, key)?;
    let (stiffness, damping) = match m.d.get_item("stiffness")? {
        Some(_) => shape_and_damping(&m)?,
        None => (StiffnessShape::Constant, MeshDamping::ContactOnly),
    };
    Ok(StageMesh {
        km: m.f64("km")?,
        cm: m.f64_or("cm", 0.0)?,
        pressure_angle_deg: m.f64("pressure_angle_deg")?,
        b: m.f64_or("b", 0.0)?,
        stiffness,
        phi_k: m.f64_or("phi_k", 0.0)?,
        em: m.f64_or("em", 0.0)?,
        er: m.f64_or("er", 0.0)?,
        phi_m: m.f64_or("phi_m", 0.0)?,
        te_cos: m.vec("te_cos")?,
        te_sin: m.vec("te_sin")?,
        damping,
        helix: helix(&m)?.map(|h| StageHelix { angle_deg: h.angle_deg, right: h.right }),
    })
}

fn planetary(e: &Elem) -> PyResult<PlanetarySpec> {
    let p = table(e, "planet")?;
    Ok(PlanetarySpec {
        name: e.str("name")?,
        sun: central(e, "sun", "base_radius")?,
        ring: central(e, "ring", "base_radius")?,
        carrier: central(e, "carrier", "radius")?,
        planet: PlanetSpec {
            mass: p.f64("mass")?,
            j: p.f64("J")?,
            base_radius: p.f64("base_radius")?,
            teeth: teeth(&p)?,
            kr: p.f64("kr")?,
            kt: p.f64("kt")?,
            cr: p.f64_or("cr", 0.0)?,
            ct: p.f64_or("ct", 0.0)?,
        },
        angles: e.vec("planet_angles")?,
        sun_planet: stage_mesh(e, "sun_planet")?,
        ring_planet: stage_mesh(e, "ring_planet")?,
        gamma_rs: e.f64_or("gamma_rs", 0.0)?,
        carrier_rotation: e.bool_or("carrier_rotation", false)?,
        held: e.read_opt::<usize>("held", "must be 0, 1 or 2")?,
        pin_errors: pairs(e.vec("pin_error_radial")?, e.vec("pin_error_tangential")?),
        spacing_errors: pairs(e.vec("spacing_error_sun")?, e.vec("spacing_error_ring")?),
        spatial: stage_spatial(e)?,
    })
}

/// A spatial stage's axial and tilting supports (`spatial = true`): each central member's
/// `kz, krx, kry, cz, crx, cry, Id` and the planet's `kz, ktilt, cz, ctilt, Id` (`Id` default
/// `J / 2`, the others 0). None: the planar stage.
fn stage_spatial(e: &Elem) -> PyResult<Option<StageSpatial>> {
    if !e.bool_or("spatial", false)? {
        return Ok(None);
    }
    let axial = |key: &str| -> PyResult<AxialSupport> {
        let c = table(e, key)?;
        let j = c.f64("J")?;
        Ok(AxialSupport {
            kz: c.f64_or("kz", 0.0)?,
            krx: c.f64_or("krx", 0.0)?,
            kry: c.f64_or("kry", 0.0)?,
            cz: c.f64_or("cz", 0.0)?,
            crx: c.f64_or("crx", 0.0)?,
            cry: c.f64_or("cry", 0.0)?,
            id: c.f64_or("Id", j / 2.0)?,
        })
    };
    let p = table(e, "planet")?;
    let j = p.f64("J")?;
    Ok(Some(StageSpatial {
        sun: axial("sun")?,
        ring: axial("ring")?,
        carrier: axial("carrier")?,
        planet: PlanetAxial { kz: p.f64_or("kz", 0.0)?, ktilt: p.f64_or("ktilt", 0.0)?, cz: p.f64_or("cz", 0.0)?, ctilt: p.f64_or("ctilt", 0.0)?, id: p.f64_or("Id", j / 2.0)? },
    }))
}

/// Two per-planet lists (either may be empty: zeros) as pairs.
fn pairs(a: Vec<f64>, b: Vec<f64>) -> Vec<[f64; 2]> {
    (0..a.len().max(b.len())).map(|i| [a.get(i).copied().unwrap_or(0.0), b.get(i).copied().unwrap_or(0.0)]).collect()
}

/// A torque's time series: `series = {time, value, interpolation}` (None without).
fn series(e: &Elem) -> PyResult<Option<SeriesSpec>> {
    let Some(s) = e.dict_opt("series", "must be a dict {time, value, interpolation}")? else { return Ok(None) };
    let interpolation = match s.str("interpolation")?.as_str() {
        "linear" => Interpolation::Linear,
        "cubic" => Interpolation::Cubic,
        other => return Err(bad(&s.name, "interpolation", &format!("= '{other}': allowed 'linear', 'cubic'"))),
    };
    Ok(Some(SeriesSpec { time: s.vec("time")?, value: s.vec("value")?, interpolation }))
}

/// A bearing's rolling-element law: `kind` "linear" (or absent: None), "ball"
/// or "roller" with `elements`, `pitch_diameter`, `element_diameter`,
/// `contact_angle_deg` (default 0), `clearance` (default 0), `contact_stiffness`.
fn rolling(e: &Elem) -> PyResult<Option<Rolling>> {
    let kind = match e.given("kind")? {
        Some(_) => e.str("kind")?,
        None => return Ok(None),
    };
    let kind = match kind.as_str() {
        "linear" => return Ok(None),
        "ball" => RollingKind::Ball,
        "roller" => RollingKind::Roller,
        other => return Err(bad(&e.name, "kind", &format!("= '{other}': allowed 'linear', 'ball', 'roller'"))),
    };
    let elements = e.int("elements")?;
    let elements = u32::try_from(elements).map_err(|_| bad(&e.name, "elements", &format!("= {elements}: allowed a number of rolling elements >= 3")))?;
    Ok(Some(Rolling {
        kind,
        elements,
        pitch_diameter: e.f64("pitch_diameter")?,
        element_diameter: e.f64("element_diameter")?,
        contact_angle_deg: e.f64_or("contact_angle_deg", 0.0)?,
        clearance: e.f64_or("clearance", 0.0)?,
        contact_stiffness: e.f64("contact_stiffness")?,
        linearized_at: None,
        defect: defect(e)?,
        rotating: match e.given("rotating")? {
            Some(_) => match e.str("rotating")?.as_str() {
                "inner" => RotatingRing::Inner,
                "outer" => RotatingRing::Outer,
                other => return Err(bad(&e.name, "rotating", &format!("= '{other}': allowed 'inner', 'outer'"))),
            },
            None => RotatingRing::Inner,
        },
    }))
}

/// A rolling bearing's localised defect: `defect = {race, angle_deg, width, depth, element}` (None without).
fn defect(e: &Elem) -> PyResult<Option<RollingDefect>> {
    let Some(s) = e.dict_opt("defect", "must be a dict {race, angle_deg, width, depth, element}")? else { return Ok(None) };
    let race = match s.str("race")?.as_str() {
        "outer" => DefectRace::Outer,
        "inner" => DefectRace::Inner,
        "ball" => DefectRace::Ball,
        other => return Err(bad(&s.name, "race", &format!("= '{other}': allowed 'outer', 'inner', 'ball'"))),
    };
    let element = s.int("element")?;
    let element = u32::try_from(element).map_err(|_| bad(&s.name, "element", &format!("= {element}: allowed the index of a rolling element >= 0")))?;
    Ok(Some(RollingDefect { race, angle_deg: s.f64("angle_deg")?, width: s.f64("width")?, depth: s.f64("depth")?, element }))
}

/// A beam shaft's part of its shaft record (`beam: {name, material: {E, G | nu, rho,
/// shear_coefficient?}, elements: [{L, od, id}], options: {shear, rotary_inertia,
/// gyroscopic}, Id: [per node], beta, axial?}`; axial false when absent), None without.
fn beam(e: &Elem) -> PyResult<Option<Box<BeamSpec>>> {
    let Some(b) = e.dict_opt("beam", "must be a dict")? else { return Ok(None) };
    let m = b.dict("material", "must be a dict")?;
    let opt = |el: &Elem, k: &str| el.read_opt::<f64>(k, "must be a number");
    let material = Material::new(m.f64("E")?, opt(&m, "G")?, opt(&m, "nu")?, m.f64("rho")?, opt(&m, "shear_coefficient")?)
        .map_err(|err| bad(&e.name, "material", &format!("is not allowed: {err}")))?;
    let elements = list(&b.d, "elements")?
        .iter()
        .map(|s| Ok(Section { length: s.f64("L")?, od: s.f64("od")?, id: s.f64_or("id", 0.0)? }))
        .collect::<PyResult<Vec<_>>>()?;
    let mut options = BeamOptions::default();
    if b.d.get_item("options")?.is_some() {
        // given as None: refused as not a dict
        let o = b.dict("options", "must be a dict")?;
        options = BeamOptions { shear: o.bool_or("shear", true)?, rotary_inertia: o.bool_or("rotary_inertia", true)?, gyroscopic: o.bool_or("gyroscopic", true)? };
    }
    // a Craig-Bampton reduction: `reduction: {kept: [node indices], modes: N}` (None: the full shaft)
    let reduction = match b.dict_opt("reduction", "must be a dict {kept, modes}")? {
        Some(r) => Some(BeamReduction { kept: r.read("kept", "must be a list of node indices >= 0")?, modes: r.index("modes")?, tilts: r.read_opt("tilts", "must be a list of booleans, one per kept node")?.unwrap_or_default() }),
        None => None,
    };
    Ok(Some(Box::new(BeamSpec { name: b.str("name")?, material, elements, options, id: b.vec("Id")?, beta: b.f64_or("beta", 0.0)?, reduction, axial: b.bool_or("axial", false)? })))
}

/// An unbalance's record (`{body, me, phase}`: kg m, rad).
fn unbalance(e: &Elem) -> PyResult<geardyn_core::train::record::UnbalanceSpec> {
    Ok(geardyn_core::train::record::UnbalanceSpec { body: e.index("body")?, me: e.f64("me")?, phase: e.f64_or("phase", 0.0)? })
}

/// Reads the record (see the module documentation).
pub fn train_record(d: &Bound<'_, PyDict>) -> PyResult<TrainRecord> {
    let bodies = list(d, "bodies")?.iter().map(body).collect::<PyResult<Vec<_>>>()?;
    let bearings = list(d, "bearings")?
        .iter()
        .map(|e| Ok(Bearing { body: e.index("body")?, kx: e.f64("kx")?, ky: e.f64("ky")?, cx: e.f64("cx")?, cy: e.f64("cy")?, rolling: rolling(e)?, coefficients: coefficients(e)? }))
        .collect::<PyResult<Vec<_>>>()?;
    let shafts = list(d, "shafts")?
        .iter()
        .map(|e| {
            let b = e.int("body_b")?;
            let body_b = match b {
                -1 => None,
                b if b >= 0 => Some(b as usize),
                b => return Err(bad(&e.name, "body_b", &format!("= {b}: allowed a body index >= 0 or -1 (ground)"))),
            };
            Ok(Shaft { body_a: e.index("body_a")?, body_b, kt: e.f64("kt")?, ct: e.f64("ct")?, beam: beam(e)? })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let meshes = list(d, "meshes")?.iter().map(mesh).collect::<PyResult<Vec<_>>>()?;
    let torques = list(d, "torques")?
        .iter()
        .map(|e| {
            Ok(TorqueSpec {
                body: e.index("body")?,
                mean: e.f64("mean")?,
                amplitude: e.f64_or("amplitude", 0.0)?,
                order: e.f64_or("order", 0.0)?,
                of: match e.given("of")? {
                    Some(_) => e.index("of")?,
                    None => e.index("body")?,
                },
                phase: e.f64_or("phase", 0.0)?,
                series: series(e)?,
                law: torque_law(e)?,
            })
        })
        .collect::<PyResult<Vec<_>>>()?;
    let top = Elem { d: d.clone(), name: String::new() };
    let reference = top.dict("reference", "must be a dict {body, speed_rpm}")?;
    Ok(TrainRecord {
        bodies,
        bearings,
        shafts,
        meshes,
        torques,
        reference_body: reference.index("body")?,
        speed_rpm: reference.f64("speed_rpm")?,
        g: top.f64_or("g", 0.0)?,
        poincare_period: top.read_opt("poincare_period", "must be a number")?,
        planetaries: list(d, "planetaries")?.iter().map(planetary).collect::<PyResult<Vec<_>>>()?,
        unbalances: list(d, "unbalances")?.iter().map(unbalance).collect::<PyResult<Vec<_>>>()?,
        couplings: list(d, "couplings")?.iter().map(coupling).collect::<PyResult<Vec<_>>>()?,
        senses: match reference.given("senses")? {
            Some(_) => match reference.str("senses")?.as_str() {
                "common" => Senses::Common,
                "physical" => Senses::Physical,
                other => return Err(bad(&reference.name, "senses", &format!("= '{other}': allowed 'common', 'physical'"))),
            },
            None => Senses::Common,
        },
    })
}

/// A linear bearing's further coefficients (`kxy, kyx, cxy, cyx, krx, kry, crx, cry, kz, cz, offset`, each
/// default 0, and `speed_table: {rpm: [...], kx: [...], ...}`), None where the record has none.
fn coefficients(e: &Elem) -> PyResult<Option<Box<LinearCoefficients>>> {
    const KEYS: [&str; 12] = ["kxy", "kyx", "cxy", "cyx", "krx", "kry", "crx", "cry", "kz", "cz", "offset", "speed_table"];
    let mut any = false;
    for k in KEYS {
        any |= e.given(k)?.is_some();
    }
    if !any {
        return Ok(None);
    }
    let table = match e.dict_opt("speed_table", "must be a dict {rpm, kx, ...}")? {
        Some(t) => {
            let mut columns = Vec::new();
            for (k, name) in TABLE_KEYS.iter().enumerate() {
                if t.given(name)?.is_some() {
                    columns.push((k, t.vec(name)?));
                }
            }
            Some(SpeedTable { rpm: t.vec("rpm")?, columns })
        }
        None => None,
    };
    Ok(Some(Box::new(keyed!(LinearCoefficients, e.f64_or(0.0), { kxy, kyx, cxy, cyx, krx, kry, crx, cry, kz, cz, offset, table = table }))))
}

/// A flexible coupling: `a`, `b` (body indices) and `kx, ky, krx, kry, kt, cx, cy, crx, cry, ct` (default 0).
fn coupling(e: &Elem) -> PyResult<CouplingSpec> {
    Ok(keyed!(CouplingSpec, e.f64_or(0.0), { a = e.index("a")?, b = e.index("b")?, kx, ky, krx, kry, kt, cx, cy, crx, cry, ct }))
}
