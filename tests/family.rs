//! `tubesynth family` and the runtime's `TubeFamily`: a small family builds with every member
//! verified and its failed cells listed; the selection rule at boundaries, with hysteresis,
//! with the conservative μ choice and with no member; a tampered member is refused.

mod common;

use common::{temp_dir, tubesynth_in};
use std::path::{Path, PathBuf};
use tubesynth::family::{member_name, parse_mu, parse_speeds};
use tubesynth_runtime::schema::{FamilyFile, MemberStatus, SchemaFile};
use tubesynth_runtime::{TubeFamily, TubeSet};

fn repo(p: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(p)
        .display()
        .to_string()
}

/// speeds 25, 27.5, 30 × μ 0.3, 0.8 of the default car: at μ 0.3 the two faster cells have no
/// tube (the yaw-rate bound μg/v̄ is smaller than the tube needs).
fn small_family(dir: &Path) -> (Option<i32>, String, String) {
    tubesynth_in(
        dir,
        &[
            "family",
            &repo("examples/vehicles/gao2014.ron"),
            "--speeds",
            "25:30:2.5",
            "--mu",
            "0.8,0.3",
            "-o",
            "fam",
        ],
    )
}

/// The member of cell (v̄, μ).
fn member_id(fam: &TubeFamily, v: f64, mu: f64) -> usize {
    (0..fam.members().len())
        .find(|&i| fam.cell(i) == (v, mu))
        .unwrap_or_else(|| panic!("no member ({v}, {mu})"))
}

#[test]
fn a_small_family_builds_verifies_and_lists_its_failures() {
    let dir = temp_dir("family-small");
    let (code, out, err) = small_family(&dir);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let ff = FamilyFile::load(&dir.join("fam/gao2014.family.json")).unwrap();
    assert_eq!(
        FamilyFile::load(&dir.join("fam/gao2014.family.ron")).unwrap(),
        ff
    );
    assert_eq!(ff.grid.speeds, vec![25.0, 27.5, 30.0]);
    assert_eq!(ff.grid.mu, vec![0.3, 0.8]);
    assert_eq!(ff.members.len(), 6);
    let failed: Vec<_> = ff
        .members
        .iter()
        .filter(|m| m.status == MemberStatus::Failed)
        .collect();
    assert_eq!(failed.len(), 2, "{out}");
    for m in &failed {
        let reason = m.reason.as_deref().unwrap();
        assert!(reason.contains("yaw_rate"), "{reason}");
        assert!(out.contains(&format!("no tube at v̄ {} m/s, μ {}: ", m.v_nominal, m.mu)));
        assert!(m.file.is_none() && m.margin.is_none());
    }
    for m in ff
        .members
        .iter()
        .filter(|m| m.status == MemberStatus::Certified)
    {
        let path = dir.join("fam").join(m.file.as_deref().unwrap());
        let set = TubeSet::load(&path).unwrap();
        assert_eq!(set.v_nominal(), m.v_nominal);
        assert_eq!(set.file().model.mu, m.mu);
        // Δ = 2.5/2 + 0.5 and the yaw-rate bound follows μg/v̄
        assert_eq!(m.vx_range, [m.v_nominal - 1.75, m.v_nominal + 1.75]);
        let yaw = set.file().vehicle.envelope.yaw_rate;
        assert!((yaw.1 - m.mu * 9.81 / m.v_nominal).abs() < 1e-12);
        assert!(m.margin.unwrap() > 1.0 && m.y_z.unwrap() > 0.0);
        let (code, _, err) = tubesynth_in(&dir, &["verify", path.to_str().unwrap()]);
        assert_eq!(code, Some(0), "{err}");
    }
    assert!(out.contains(&format!(
        "{} of 6 members certified, {} failed",
        6 - failed.len(),
        failed.len()
    )));
    let svg = std::fs::read_to_string(dir.join("fam/gao2014.family.svg")).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    assert!(svg.contains("E: a tightened set is empty"));
}

#[test]
fn selection_follows_the_rule() {
    let dir = temp_dir("family-select");
    let (code, out, err) = small_family(&dir);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let fam = TubeFamily::load(&dir.join("fam/gao2014.family.json")).unwrap();
    let id = |v: f64, mu: f64| member_id(&fam, v, mu);
    let at = |vx: f64| [0.0, vx, 0.0, 0.0, 0.0, 0.0];
    assert_eq!(fam.members().len(), 4);
    // the conservative μ: the largest member μ not above μ̂
    assert_eq!(fam.select(&at(25.0), 0.8, None), Some(id(25.0, 0.8)));
    assert_eq!(fam.select(&at(25.0), 0.95, None), Some(id(25.0, 0.8)));
    assert_eq!(fam.mu_for(0.79), Some(0.3));
    assert_eq!(fam.select(&at(25.0), 0.79, None), Some(id(25.0, 0.3)));
    assert_eq!(fam.mu_for(0.29), None);
    assert_eq!(fam.select(&at(25.0), 0.29, None), None);
    // μ̂ 0.5 at 27.5 m/s: the μ 0.3 member there has no tube, and 25's is out of range
    assert_eq!(fam.select(&at(27.5), 0.5, None), None);
    // nearest v̄ on entry; hysteresis: the current member is kept until another is nearer by
    // more than SWITCH_HYSTERESIS (0.25 m/s), so between 26.125 and 26.375 neither switches
    assert_eq!(fam.select(&at(26.3), 0.8, None), Some(id(27.5, 0.8)));
    let (v25, v27) = (Some(id(25.0, 0.8)), Some(id(27.5, 0.8)));
    assert_eq!(fam.select(&at(26.3), 0.8, v25), v25);
    assert_eq!(fam.select(&at(26.4), 0.8, v25), v27);
    assert_eq!(fam.select(&at(26.2), 0.8, v27), v27);
    assert_eq!(fam.select(&at(26.1), 0.8, v27), v25);
    // out of the current member's range: it is left even when no other is nearer by the margin
    assert_eq!(fam.select(&at(26.9), 0.8, v25), v27);
    // a μ̂ drop moves to the lower-μ member even while the current one is valid
    assert_eq!(
        fam.select(&at(25.0), 0.5, Some(id(25.0, 0.8))),
        Some(id(25.0, 0.3))
    );
    // boundaries: entry needs the state ENTRY_MARGIN inside the tightened vx_p bounds
    assert_eq!(fam.select(&at(23.0), 0.8, None), None);
    assert_eq!(fam.select(&at(32.0), 0.8, None), None);
    let lowest_entry = (0..2000)
        .map(|k| 23.0 + k as f64 * 0.001)
        .find(|&vx| fam.select(&at(vx), 0.8, None).is_some())
        .unwrap();
    let h = {
        let set = &fam.members()[id(25.0, 0.8)];
        set.file().tube.box_radius[1]
    };
    let expected = 23.25 + h + tubesynth_runtime::family::ENTRY_MARGIN;
    assert!(
        (lowest_entry - expected).abs() < 2e-3,
        "{lowest_entry} vs {expected}"
    );
    // a state outside the tightened envelope in another row is not entered
    let mut off = at(25.0);
    off[4] = 3.49;
    assert_eq!(fam.select(&off, 0.8, None), None);
    // what a caller may plan with when nothing applies: μ̂'s μ (else the lowest), nearest v̄
    assert_eq!(fam.nearest(&off, 0.8), id(25.0, 0.8));
    assert_eq!(fam.nearest(&at(23.0), 0.9), id(25.0, 0.8));
    assert_eq!(fam.nearest(&at(29.0), 0.8), id(30.0, 0.8));
    assert_eq!(fam.nearest(&at(29.0), 0.1), id(25.0, 0.3));
}

#[test]
fn a_tampered_member_is_refused_naming_it() {
    let dir = temp_dir("family-tamper");
    let (code, out, err) = small_family(&dir);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let name = member_name("gao2014", 25.0, 0.8);
    let p = dir.join(format!("fam/members/{name}.tube.json"));
    let text = std::fs::read_to_string(&p).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let k = v["gain"]["k"][1][4].as_f64().unwrap();
    v["gain"]["k"][1][4] = serde_json::json!(k * 0.5);
    std::fs::write(&p, serde_json::to_string(&v).unwrap()).unwrap();
    let e = TubeFamily::load(&dir.join("fam/gao2014.family.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains(&format!("members/{name}.tube.json")), "{e}");
}

#[test]
fn bad_grids_are_refused() {
    assert_eq!(parse_speeds("10:35:2.5").unwrap().0.len(), 11);
    assert_eq!(parse_mu("1.0, 0.3,0.5,0.3").unwrap(), vec![0.3, 0.5, 1.0]);
    for bad in ["10:35", "10:5:1", "0.5:10:1", "10:35:0", "a:b:c"] {
        assert!(parse_speeds(bad).is_err(), "{bad}");
    }
    for bad in ["", "0.3,x", "0", "2.0"] {
        assert!(parse_mu(bad).is_err(), "{bad}");
    }
    let dir = temp_dir("family-bad");
    let (code, _, err) = tubesynth_in(
        &dir,
        &[
            "family",
            &repo("examples/vehicles/gao2014.ron"),
            "--speeds",
            "10:35",
            "--mu",
            "0.3",
        ],
    );
    assert_eq!(code, Some(1));
    assert!(
        err.contains("--speeds \"10:35\": expected LO:HI:STEP"),
        "{err}"
    );
}

#[test]
fn the_scheduler_re_anchors_on_a_switch() {
    use tubesynth_runtime::{MpcSettings, Schedule, Scheduler};
    let dir = temp_dir("family-scheduler");
    let (code, out, err) = small_family(&dir);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let fam = TubeFamily::load(&dir.join("fam/gao2014.family.json")).unwrap();
    let id = |v: f64, mu: f64| member_id(&fam, v, mu);
    let (m25, m275, m25_low) = (id(25.0, 0.8), id(27.5, 0.8), id(25.0, 0.3));
    let mut s = Scheduler::new(fam, MpcSettings::default()).unwrap();
    // every member's QP workspace exists before the first step
    assert!(s.controllers().iter().all(|c| c.is_prepared()));
    let u = [0.0; 3];
    // the first choice anchors ξ̄ to ξ
    let xi = [0.0, 25.0, 0.0, 0.0, 0.3, 0.0];
    let mut xi_bar = [0.1, 24.9, 0.0, 0.0, 0.0, 0.0];
    let p = s.step(&xi, &mut xi_bar, 0.8, &u, &[], &[]).unwrap();
    assert_eq!(
        p.schedule,
        Schedule::Switched {
            from: None,
            to: m25
        }
    );
    assert_eq!(xi_bar, xi);
    assert_eq!(p.plan.as_ref().unwrap().states[0], xi);
    // kept (27.5 is not nearer by the hysteresis): ξ̄ is the caller's, untouched
    let xi = [0.0, 26.3, 0.0, 0.0, 0.3, 0.0];
    let mut xi_bar = [0.02, 26.25, 0.0, 0.0, 0.28, 0.0];
    let kept = xi_bar;
    let p = s.step(&xi, &mut xi_bar, 0.8, &u, &[], &[]).unwrap();
    assert_eq!(p.schedule, Schedule::Kept(m25));
    assert_eq!(xi_bar, kept);
    assert_eq!(s.switches(), 0);
    // 27.5 is nearer by more than the hysteresis: a switch, re-anchored, planned from ξ by
    // 27.5's controller
    let xi = [0.0, 26.5, 0.0, 0.0, 0.3, 0.0];
    let p = s.step(&xi, &mut xi_bar, 0.8, &u, &[], &[]).unwrap();
    assert_eq!(
        p.schedule,
        Schedule::Switched {
            from: Some(m25),
            to: m275
        }
    );
    assert_eq!(xi_bar, xi);
    let plan = p.plan.unwrap();
    assert_eq!(plan.states[0], xi);
    assert_eq!(s.switches(), 1);
    assert_eq!(s.current(), Some(m275));
    assert_eq!(s.active_set().unwrap().v_nominal(), 27.5);
    // a driver's reference speed reaches every member's controller
    let last_vx = |s: &mut Scheduler, v: f64| {
        s.set_reference(Some([0.0, v, 0.0, 0.0, 0.0, 0.0])).unwrap();
        let mut xi_bar = xi;
        let p = s.step(&xi, &mut xi_bar, 0.8, &u, &[], &[]).unwrap();
        assert_eq!(p.schedule, Schedule::Kept(m275));
        p.plan.unwrap().states.last().unwrap()[1]
    };
    let (slower, faster) = (last_vx(&mut s, 26.0), last_vx(&mut s, 29.0));
    assert!(faster > slower + 0.1, "{slower} {faster}");
    assert!(s.set_reference(Some([f64::NAN; 6])).is_err());
    // nothing applies below every member's μ
    let p = s.step(&xi, &mut xi_bar, 0.1, &u, &[], &[]).unwrap();
    assert_eq!(p.schedule, Schedule::NoMember);
    assert!(p.plan.is_none() && s.current().is_none());
    // a caller that must keep driving plans from ξ on the nearest member, which stays inactive
    let (j, plan) = s.plan_without_member(&xi, 0.1, &u, &[], &[]).unwrap();
    assert_eq!(j, m25_low);
    assert_eq!(plan.states[0], xi);
    assert!(s.current().is_none());
    // the next selected member is entered by a switch from none
    let p = s.step(&xi, &mut xi_bar, 0.8, &u, &[], &[]).unwrap();
    assert_eq!(
        p.schedule,
        Schedule::Switched {
            from: None,
            to: m275
        }
    );
}

#[test]
fn tuning_the_members_certifies_cells_the_template_weights_cannot() {
    // at μ 0.3 and 27.5 m/s the template's weights leave an empty yaw-rate set; tuned from
    // the certified 25 m/s neighbour's weights, the cell certifies
    let dir = temp_dir("family-tune");
    let (code, out, err) = tubesynth_in(
        &dir,
        &[
            "family",
            &repo("examples/vehicles/gao2014.ron"),
            "--speeds",
            "25:27.5:2.5",
            "--mu",
            "0.3",
            "--tune",
            "--tune-budget",
            "150",
            "-o",
            "fam",
        ],
    );
    assert_eq!(code, Some(0), "{out}\n{err}");
    assert!(out.contains("2 of 2 members certified, 0 failed"), "{out}");
    let fam = TubeFamily::load(&dir.join("fam/gao2014.family.ron")).unwrap();
    let tuned = &fam.members()[member_id(&fam, 27.5, 0.3)];
    assert_ne!(
        tuned.file().vehicle.tube_gain,
        tubesynth::vehicle::VehicleFile::parse(tubesynth::vehicle::DEFAULT_VEHICLE)
            .unwrap()
            .tube_gain
    );
}

#[test]
fn an_edited_family_file_is_refused_naming_the_field() {
    let dir = temp_dir("family-edit");
    let (code, out, err) = small_family(&dir);
    assert_eq!(code, Some(0), "{out}\n{err}");
    let p = dir.join("fam/gao2014.family.json");
    let text = std::fs::read_to_string(&p).unwrap();
    for (edit, needle) in [
        (r#""v_nominal": 27.5"#, "the grid's cell is"),
        (r#""format": "tubesynth-family""#, "format"),
    ] {
        let bad = match needle {
            "format" => text.replacen(edit, r#""format": "tubesynth-tube""#, 1),
            _ => text.replacen(edit, r#""v_nominal": 26.0"#, 1),
        };
        assert_ne!(bad, text, "{edit}");
        let q = dir.join("fam/edited.family.json");
        std::fs::write(&q, bad).unwrap();
        let e = TubeFamily::load(&q).unwrap_err().to_string();
        assert!(e.contains(needle), "{edit}: {e}");
    }
}
