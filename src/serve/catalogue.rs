//! The scenes `serve` offers, loaded once at start-up (the shipped ones from the binary, and
//! one from the command line), and the page's inputs for each: the values a request may
//! change, with their units and bounds.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use crate::error::Result;
use crate::scene::{self, shipped, GrfCurve, Scene};

/// One scene the server offers: loaded and validated at start-up, so that no request reads a
/// file.
#[derive(Debug, Clone)]
pub struct ServedScene {
    /// The name requests and the page use: `sj_bw`, `athlete/sj_bw`, or the command-line
    /// file's path as given.
    pub name: String,
    /// The scene as loaded, before any request's changes.
    pub scene: Scene,
    /// Its measured GRF curve, read at start-up.
    pub measured_grf: Option<GrfCurve>,
}

/// The scenes offered, and which one the page opens.
#[derive(Debug, Clone)]
pub struct Catalogue {
    /// In the page's order: the command-line scene (if any), the published setups, the
    /// calibrated athlete's.
    pub scenes: Vec<ServedScene>,
    /// The name of the scene the page opens with.
    pub default: String,
}

impl Catalogue {
    /// The shipped scenes, and `extra` (a scene file, or a shipped scene's name) first if
    /// given; it becomes the default.
    pub fn load(extra: Option<&Path>) -> Result<Catalogue> {
        let mut scenes = Vec::new();
        for s in shipped::all_scenes() {
            let scene = scene::load_shipped(s, &[])?;
            scenes.push(ServedScene {
                name: s.name.to_string(),
                measured_grf: scene::load_measured_grf(&scene)?,
                scene,
            });
        }
        let mut default = shipped::DEFAULT_SCENE.to_string();
        if let Some(path) = extra {
            match shipped::scene(path).filter(|_| !path.exists()) {
                Some(s) => default = s.name.to_string(),
                None => {
                    let scene = scene::load_scene(path, &[])?;
                    let name = path.display().to_string();
                    scenes.retain(|s| s.name != name);
                    scenes.insert(
                        0,
                        ServedScene {
                            name: name.clone(),
                            measured_grf: scene::load_measured_grf(&scene)?,
                            scene,
                        },
                    );
                    default = name;
                }
            }
        }
        Ok(Catalogue { scenes, default })
    }

    /// The scene of that name.
    pub fn get(&self, name: &str) -> Option<&ServedScene> {
        self.scenes.iter().find(|s| s.name == name)
    }

    /// The names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.scenes.iter().map(|s| s.name.as_str()).collect()
    }
}

/// A value the page lets the user change: an override path and how to show it.
#[derive(Debug, Clone, Serialize)]
pub struct Input {
    /// The `--set` path (`activation.timing.knee.onset_s`), or `load` (the barbell load, kg,
    /// as `--load`) or `dt` (the time step, s, as `--dt`).
    pub path: String,
    /// What the page calls it.
    pub label: String,
    /// The unit shown.
    pub unit: &'static str,
    /// Shown value = value × scale (s shown in ms: 1000).
    pub scale: f64,
    /// The scene's value, in the path's own unit.
    pub value: f64,
    /// Lowest and highest value the page offers, in the path's own unit.
    pub min: f64,
    /// See `min`.
    pub max: f64,
}

/// A group of inputs under one heading.
#[derive(Debug, Clone, Serialize)]
pub struct InputGroup {
    /// The heading.
    pub title: String,
    /// The inputs.
    pub inputs: Vec<Input>,
}

/// A contact setting of the scene, as the page changes it: a `--set` of the whole setting
/// (`contact_settings.soft=Soft(natural_frequency_hz: 30.0, damping_ratio: 1.0)`) built
/// from `variant` and `fields`.
#[derive(Debug, Clone, Serialize)]
pub struct ContactChoice {
    /// Its key in `contact_settings`.
    pub name: String,
    /// The RON variant name (`Soft`).
    pub variant: String,
    /// Every field of the variant with its value (integers stay integers).
    pub fields: BTreeMap<String, serde_json::Value>,
    /// The inputs of its numeric parameters: `contact_settings.NAME.FIELD` for the
    /// variant's fields, `subject.foot_contact.*` for the Hunt–Crossley contact.
    pub inputs: Vec<Input>,
}

/// What the page needs to show a scene's controls.
#[derive(Debug, Clone, Serialize)]
pub struct SceneControls {
    /// The served name.
    pub name: String,
    /// The scene's own name (`SJbw`).
    pub title: String,
    /// The torque-generator model (`A` or `B`).
    pub model: scene::TorqueModel,
    /// The contact setting in use.
    pub contact: String,
    /// The scene's contact settings.
    pub contacts: Vec<ContactChoice>,
    /// Timing, fall, tendons, load and time step.
    pub groups: Vec<InputGroup>,
}

const JOINTS: [&str; 3] = ["hip", "knee", "ankle"];

fn input(
    path: String,
    label: String,
    unit: &'static str,
    scale: f64,
    value: f64,
    range: [f64; 2],
) -> Input {
    Input {
        path,
        label,
        unit,
        scale,
        value,
        min: range[0].min(value),
        max: range[1].max(value),
    }
}

/// A range around a value that has no bounds of its own: a quarter to four times it.
fn around(v: f64) -> [f64; 2] {
    if v > 0.0 {
        [v / 4.0, v * 4.0]
    } else {
        [0.0, 1.0]
    }
}

/// The inputs of `path` prefix `base` for each joint field present in the scene.
fn joint_inputs(
    sc: &Scene,
    base: &str,
    fields: &[(&str, &str, &'static str, f64, [f64; 2])],
) -> Vec<Input> {
    let mut out = Vec::new();
    for j in JOINTS {
        for &(field, label, unit, scale, range) in fields {
            let path = format!("{base}.{j}.{field}");
            if let Ok(v) = scene::value_at(sc, &path) {
                let range = if range[0] < range[1] {
                    range
                } else {
                    around(v)
                };
                out.push(input(path, format!("{j} {label}"), unit, scale, v, range));
            }
        }
    }
    out
}

/// The controls of one served scene.
pub fn controls(s: &ServedScene) -> SceneControls {
    let sc = &s.scene;
    let b = sc.search_bounds;
    let mut groups = vec![InputGroup {
        title: "Activation timing".into(),
        inputs: joint_inputs(
            sc,
            "activation.timing",
            &[
                ("ramp_s", "ramp", "ms", 1e3, b.ramp_s),
                ("onset_s", "onset", "ms", 1e3, b.onset_s),
            ],
        ),
    }];
    if let Some(fall) = &sc.activation.fall {
        let fb = fall.bounds;
        groups.push(InputGroup {
            title: "Activation fall".into(),
            inputs: joint_inputs(
                sc,
                "activation.fall.timing",
                &[
                    ("level", "end level", "", 1.0, fb.level),
                    ("ramp_s", "fall time", "ms", 1e3, fb.ramp_s),
                    ("delay_s", "fall delay", "ms", 1e3, fb.delay_s),
                ],
            ),
        });
    }
    let tendon_base = if sc.tendons.is_some() {
        Some("tendons")
    } else if sc.subject.tendons.is_some() {
        Some("subject.tendons")
    } else {
        None
    };
    if let Some(base) = tendon_base {
        groups.push(InputGroup {
            title: "Tendons".into(),
            inputs: joint_inputs(
                sc,
                base,
                &[
                    (
                        "stiffness_nm_per_rad",
                        "stiffness",
                        "N m/rad",
                        1.0,
                        [0.0, 0.0],
                    ),
                    (
                        "stretch_at_max_isometric_rad",
                        "stretch at T0",
                        "deg",
                        180.0 / std::f64::consts::PI,
                        [0.0, 0.0],
                    ),
                ],
            ),
        });
    }
    let load = sc.barbell.map_or(0.0, |b| b.mass_kg);
    groups.push(InputGroup {
        title: "Load and time step".into(),
        inputs: vec![
            input(
                "load".into(),
                "barbell load".into(),
                "kg",
                1.0,
                load,
                [0.0, 200.0],
            ),
            input(
                "dt".into(),
                "time step".into(),
                "ms",
                1e3,
                sc.integration.dt_s,
                [1e-4, 1e-3],
            ),
        ],
    });
    SceneControls {
        name: s.name.clone(),
        title: sc.name.clone(),
        model: sc.torque_model,
        contact: sc.contact.clone(),
        contacts: sc
            .contact_settings
            .iter()
            .map(|(name, model)| contact_choice(sc, name, model))
            .collect(),
        groups,
    }
}

/// The Hunt–Crossley contact's inputs: the subject's `foot_contact`, within its bounds.
fn foot_contact_inputs(fc: &scene::FootContact) -> Vec<Input> {
    let b = fc.bounds;
    [
        (
            "stiffness",
            "sole stiffness",
            "N/m^n",
            fc.stiffness,
            b.stiffness,
        ),
        (
            "toe_stiffness",
            "toe stiffness",
            "N/m^n",
            fc.toe_stiffness,
            b.toe_stiffness,
        ),
        (
            "dissipation_s_per_m",
            "dissipation",
            "s/m",
            fc.dissipation_s_per_m,
            b.dissipation_s_per_m,
        ),
        ("exponent", "exponent", "", fc.exponent, (1.0, 2.0)),
    ]
    .into_iter()
    .map(|(field, label, unit, value, (lo, hi))| {
        input(
            format!("subject.foot_contact.{field}"),
            label.into(),
            unit,
            1.0,
            value,
            [lo, hi],
        )
    })
    .collect()
}

/// A contact setting's variant, fields and inputs.
fn contact_choice(sc: &Scene, name: &str, model: &scene::ContactModel) -> ContactChoice {
    let value = serde_json::to_value(model).unwrap_or(serde_json::Value::Null);
    let (variant, fields) = match value {
        serde_json::Value::String(v) => (v, BTreeMap::new()),
        serde_json::Value::Object(m) => match m.into_iter().next() {
            Some((v, serde_json::Value::Object(f))) => (v, f.into_iter().collect()),
            Some((v, _)) => (v, BTreeMap::new()),
            None => (String::new(), BTreeMap::new()),
        },
        _ => (String::new(), BTreeMap::new()),
    };
    let inputs = if model.is_hunt_crossley() {
        foot_contact_inputs(&sc.subject.foot_contact)
    } else {
        fields
            .iter()
            .filter(|(_, v)| v.is_f64())
            .filter_map(|(f, v)| v.as_f64().map(|v| (f, v)))
            .map(|(f, v)| {
                let path = format!("contact_settings.{name}.{f}");
                input(path, f.replace('_', " "), "", 1.0, v, around(v))
            })
            .collect()
    };
    ContactChoice {
        name: name.to_string(),
        variant,
        fields,
        inputs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_input_path_names_a_number_of_its_scene() {
        let mut cat = Catalogue::load(None).unwrap();
        assert_eq!(cat.default, "sj_bw");
        assert!(cat.get("athlete/sj_50kg").is_some());
        // A scene with the fall and tendons on shows them.
        let mut on = cat.get("sj_bw").unwrap().clone();
        on.name = "with fall and tendons".into();
        on.scene.activation.fall = Some(scene::DEFAULT_FALL);
        let t = scene::Tendon::stretch(0.1);
        on.scene.tendons = Some(scene::Joints {
            hip: t,
            knee: t,
            ankle: t,
        });
        let titles: Vec<(String, usize)> = controls(&on)
            .groups
            .iter()
            .map(|g| (g.title.clone(), g.inputs.len()))
            .collect();
        assert_eq!(titles[1], ("Activation fall".to_string(), 9));
        assert_eq!(titles[2], ("Tendons".to_string(), 3));
        cat.scenes.push(on);
        for s in &cat.scenes {
            let c = controls(s);
            assert_eq!(
                c.groups[0].inputs.len(),
                6,
                "{}: three ramps, three onsets",
                s.name
            );
            let contact_inputs = c.contacts.iter().flat_map(|k| &k.inputs);
            for i in c
                .groups
                .iter()
                .flat_map(|g| &g.inputs)
                .chain(contact_inputs)
            {
                if i.path == "load" || i.path == "dt" {
                    continue;
                }
                if i.path.starts_with("contact_settings.") {
                    continue; // a variant's field: set with the whole setting
                }
                let v = scene::value_at(&s.scene, &i.path).unwrap();
                assert_eq!(v, i.value, "{} {}", s.name, i.path);
                assert!(i.min <= v && v <= i.max, "{} {}", s.name, i.path);
            }
        }
    }
}
