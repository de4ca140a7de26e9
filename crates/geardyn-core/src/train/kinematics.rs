//! Nominal speeds of a train: every body's speed as an exact ratio of the
//! reference speed, from the tooth counts along the meshes (`w_b = w_a z_a /
//! z_b`) and the shafts (equal speeds; ground turns at 0).

use super::checks::invalid;
use super::planetary::MEMBERS;
use super::ratio::Ratio;
use super::record::{Senses, TrainRecord};
use crate::error::Result;

/// The speed ratio `w_i / w_ref` of every body.
pub fn speed_ratios(r: &TrainRecord) -> Result<Vec<Ratio>> {
    let n = r.rotor_count();
    let nb = r.bodies.len();
    let mut ratio: Vec<Option<Ratio>> = vec![None; n];
    // How each body got its speed, for the message of an inconsistent loop.
    let mut via: Vec<String> = vec![String::new(); n];
    ratio[r.reference_body] = Some(Ratio::ONE);
    via[r.reference_body] = "speed.body".into();
    let overflow = || invalid("", "mesh", "tooth counts", "allowed speed ratios that fit 128-bit integers");
    // Propagate over the elements until nothing changes (at most n sweeps),
    // first from the reference, then through the couplings too (so that a coupling
    // joining two speeds the meshes already fix is checked as the coupling), then
    // from the ground for bodies only it reaches.
    let links = r.speed_links();
    let n_shafts = r.shafts.len();
    for (from_ground, couplings) in [(false, false), (false, true), (true, true)] {
        loop {
            let mut changed = false;
            for &(a, body_b, i) in &links {
                if i >= n_shafts && !couplings {
                    continue;
                }
                let rb = match body_b {
                    Some(b) => ratio[b],
                    None if from_ground => Some(Ratio::ZERO),
                    None => None,
                };
                match (ratio[a], rb, body_b) {
                    (None, Some(v), _) => {
                        ratio[a] = Some(v);
                        via[a] = r.link_name(i).0;
                        changed = true;
                    }
                    (Some(v), None, Some(b)) => {
                        ratio[b] = Some(v);
                        via[b] = r.link_name(i).0;
                        changed = true;
                    }
                    _ => {}
                }
            }
            for (s, p) in r.planetaries.iter().enumerate() {
                // the held member does not turn; the other two follow by Willis' relation
                let o = nb + 3 * s;
                let held = p.held();
                if ratio[o + held].is_none() {
                    ratio[o + held] = Some(Ratio::ZERO);
                    via[o + held] = format!("planetary[{s}].{}.kt (held)", MEMBERS[held]);
                    changed = true;
                }
                let known = (0..3).find(|&k| k != held && ratio[o + k].is_some());
                if let Some(k) = known {
                    if (0..3).any(|j| ratio[o + j].is_none()) {
                        let v = p.member_ratios((k, ratio[o + k].unwrap())).ok_or_else(overflow)?;
                        for j in 0..3 {
                            if ratio[o + j].is_none() {
                                ratio[o + j] = Some(v[j]);
                                via[o + j] = format!("planetary[{s}]");
                                changed = true;
                            }
                        }
                    }
                }
            }
            for (i, m) in r.meshes.iter().enumerate() {
                let (a, b) = (m.gear_a, m.gear_b);
                let (za, zb) = (r.bodies[a].teeth as u128, r.bodies[b].teeth as u128);
                match (ratio[a], ratio[b]) {
                    (Some(v), None) => {
                        ratio[b] = Some(v.scaled(za, zb).ok_or_else(overflow)?);
                        via[b] = format!("mesh[{i}]");
                        changed = true;
                    }
                    (None, Some(v)) => {
                        ratio[a] = Some(v.scaled(zb, za).ok_or_else(overflow)?);
                        via[a] = format!("mesh[{i}]");
                        changed = true;
                    }
                    _ => {}
                }
            }
            if !changed {
                break;
            }
        }
    }
    if let Some(i) = ratio.iter().position(|v| v.is_none()) {
        return Err(invalid(
            &r.body_key(i),
            "name",
            format!("'{}'", r.rotor_name(i)),
            &format!("allowed a body that a path of meshes and shafts joins to the reference body '{}' (no path reaches it)", r.rotor_name(r.reference_body)),
        ));
    }
    let ratio: Vec<Ratio> = ratio.into_iter().map(|v| v.unwrap()).collect();
    let name = |i: usize| r.rotor_name(i);
    let rpm = |v: Ratio| v.value() * r.speed_rpm;
    // the couplings first (a coupling joins shafts that turn on their own: name it where the speeds differ)
    let coupling = |i: usize| i >= r.shafts.len();
    for &(body_a, body_b, i) in links.iter().filter(|l| coupling(l.2)).chain(links.iter().filter(|l| !coupling(l.2))) {
        let a = ratio[body_a];
        let b = body_b.map_or(Ratio::ZERO, |b| ratio[b]);
        if a != b {
            let other = body_b.map_or("ground".to_string(), |b| format!("'{}' ({} r/min, by {})", name(b), rpm(ratio[b]), via[b]));
            let (link, field, what) = r.link_name(i);
            return Err(invalid(
                &link,
                field,
                format!("'{}'", body_b.map_or("ground".to_string(), name)),
                &format!(
                    "allowed a consistent loop: the {what} ties '{}' ({} r/min, by {}) to {}, which turn at different speeds",
                    name(body_a),
                    rpm(a),
                    via[body_a],
                    other
                ),
            ));
        }
    }
    for (i, m) in r.meshes.iter().enumerate() {
        let (a, b) = (m.gear_a, m.gear_b);
        let (za, zb) = (r.bodies[a].teeth as u128, r.bodies[b].teeth as u128);
        if ratio[a].scaled(za, zb).ok_or_else(overflow)? != ratio[b] {
            return Err(invalid(
                &format!("mesh[{i}]"),
                "gear_b",
                format!("'{}'", name(b)),
                &format!(
                    "allowed a consistent loop: '{}' turns at {} r/min (by {}), so '{}' must turn at {} r/min, but turns at {} r/min (by {})",
                    name(a),
                    rpm(ratio[a]),
                    via[a],
                    name(b),
                    rpm(ratio[a]) * za as f64 / zb as f64,
                    rpm(ratio[b]),
                    via[b]
                ),
            ));
        }
    }
    for (s, p) in r.planetaries.iter().enumerate() {
        let o = nb + 3 * s;
        let k = (0..3).find(|&k| k != p.held()).unwrap();
        let want = p.member_ratios((k, ratio[o + k])).ok_or_else(overflow)?;
        if let Some(j) = (0..3).find(|&j| want[j] != ratio[o + j]) {
            return Err(invalid(
                &format!("planetary[{s}]"),
                MEMBERS[j],
                format!("'{}'", r.rotor_name(o + j)),
                &format!(
                    "allowed a consistent train: Willis' relation with the held member at rest gives '{}' {} r/min, but it turns at {} r/min (by {})",
                    r.rotor_name(o + j),
                    rpm(want[j]),
                    rpm(ratio[o + j]),
                    via[o + j]
                ),
            ));
        }
    }
    Ok(ratio)
}

/// Each body's sense of rotation in the common lateral frame, `+1` (counter-clockwise seen
/// from +z) or `-1` (`[speed] senses`, docs/model.md, "Sense of rotation"): all `+1` with
/// [`Senses::Common`]; with [`Senses::Physical`] the reference's `+1`, an external mesh flips
/// it and a shaft or a coupling keeps it (a body that no mesh, shaft or coupling joins to a
/// turning one: `+1`). A train with a planetary stage is refused (its members keep the common
/// convention), and so is a loop of meshes that would make one body turn both ways.
pub fn senses(r: &TrainRecord) -> Result<Vec<f64>> {
    let nb = r.bodies.len();
    let mut sense: Vec<Option<f64>> = vec![None; nb];
    if r.senses == Senses::Common {
        return Ok(vec![1.0; nb]);
    }
    if let Some(p) = r.planetaries.first() {
        return Err(invalid(
            "speed",
            "senses",
            "'physical'",
            &format!("allowed 'common' (the default) on a train with a [[planetary]] stage ('{}': its members' senses are not modelled)", p.name),
        ));
    }
    sense[r.reference_body] = Some(1.0);
    // (a, b, flip, element and field for a message)
    let mut links: Vec<(usize, usize, f64, String)> =
        r.speed_links().into_iter().filter_map(|(a, b, i)| b.map(|b| (a, b, 1.0, r.link_name(i).0))).collect();
    links.extend(r.meshes.iter().enumerate().map(|(i, m)| (m.gear_a, m.gear_b, -1.0, format!("mesh[{i}]"))));
    // from the reference, then from any body left (a part of the train only the ground reaches)
    loop {
        loop {
            let mut changed = false;
            for (a, b, flip, _) in &links {
                match (sense[*a], sense[*b]) {
                    (Some(s), None) => sense[*b] = Some(s * flip),
                    (None, Some(s)) => sense[*a] = Some(s * flip),
                    _ => continue,
                }
                changed = true;
            }
            if !changed {
                break;
            }
        }
        match sense.iter().position(|s| s.is_none()) {
            Some(i) => sense[i] = Some(1.0),
            None => break,
        }
    }
    let sense: Vec<f64> = sense.into_iter().map(|s| s.unwrap()).collect();
    if let Some((a, b, flip, e)) = links.iter().find(|(a, b, flip, _)| sense[*b] != sense[*a] * flip) {
        let how = if *flip < 0.0 { "an external mesh turns its gears in opposite senses" } else { "a shaft or a coupling turns its ends in one sense" };
        return Err(invalid(
            "speed",
            "senses",
            "'physical'",
            &format!(
                "allowed 'common' for this train: {how}, but the loop through {e} makes '{}' and '{}' turn {} (a loop of an odd number of external meshes)",
                r.bodies[*a].name,
                r.bodies[*b].name,
                if sense[*a] == sense[*b] { "in one sense" } else { "in opposite senses" }
            ),
        ));
    }
    Ok(sense)
}
