//! Scene files: the RON description of a subject and a condition, parsed, merged and validated.
//!
//! A scene file (`scenes/sj_bw.ron`) describes one condition (barbell, start posture, torque
//! model, activation timings, contact, integration, measured targets) and refers to a subject
//! file (`scenes/subject_athlete.ron`: segments, foot, toe, torque generators) by a path
//! relative to the scene file, or holds the subject inline. [`load_scene`] reads both, applies
//! command-line overrides ([`Override`]) and validates every value, so that everything
//! downstream can trust a [`Scene`]. All quantities are SI (m, kg, s, rad, N, N m).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

mod format;
mod overrides;
mod pose;
mod subject;
mod tendons;
mod validate;

pub mod check;
pub mod ranges;
pub mod rest;
pub mod shipped;
pub mod statics;

pub use format::*;
pub use overrides::*;
pub use pose::*;
pub use subject::*;
pub use tendons::*;
pub use validate::*;

/// Default position of a barbell on the upper-body axis when `--load` adds one to a scene
/// that has none (docs/model.md §4).
pub const DEFAULT_BARBELL_DISTANCE_M: f64 = 0.60;

pub(crate) fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

pub(crate) fn parse<T: serde::de::DeserializeOwned>(path: &Path, text: &str) -> Result<T> {
    ron::from_str(text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        line: e.span.start.line,
        col: e.span.start.col,
        message: plain_ron_message(&e.code.to_string()),
    })
}

/// RON's message in the words of the file format: no internal type names.
fn plain_ron_message(message: &str) -> String {
    message
        .replace("Unexpected missing field named", "missing field")
        .replace("Unexpected field named", "unknown field")
        .replace("Unexpected variant named", "unknown variant")
        .replace("in `SceneOf`", "in the scene")
        .replace("struct `SceneOf`", "the scene `( ... )`")
        .replace("`SceneOf`", "the scene")
}

/// Parses a scene from RON text; `path` names it in errors and anchors a subject file.
pub fn parse_scene(path: &Path, text: &str, overrides: &[Override]) -> Result<Scene> {
    parse_scene_with(path, text, overrides, &|p, _| std::fs::read_to_string(p))
}

/// Parses a scene whose subject file (`File(rel)`, resolved to a path beside `path`) is read
/// by `read_subject(resolved, rel)`: from disk, or from the shipped files.
fn parse_scene_with(
    path: &Path,
    text: &str,
    overrides: &[Override],
    read_subject: &dyn Fn(&Path, &str) -> std::io::Result<String>,
) -> Result<Scene> {
    let file: SceneFile = parse(path, text)?;
    let (subject, subject_path) = match file.subject.clone() {
        SubjectSource::Inline(s) => (*s, path.to_path_buf()),
        SubjectSource::File(rel) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(&rel);
            let text = read_subject(&p, &rel).map_err(|e| Error::Invalid {
                path: path.to_path_buf(),
                field: "subject".into(),
                message: format!("cannot read the subject file `{}`: {e}", p.display()),
            })?;
            let s: Subject = parse(&p, &text)?;
            (s, p)
        }
    };
    validate_subject(&subject).map_err(|(field, message)| Error::Invalid {
        path: subject_path.clone(),
        field: format!("subject.{field}"),
        message,
    })?;
    let mut scene = Scene {
        name: file.name,
        subject,
        barbell: file.barbell,
        start_posture: file.start_posture,
        torque_model: file.torque_model,
        activation: file.activation,
        hold_s: file.hold_s,
        contact: file.contact,
        contact_settings: file.contact_settings,
        friction: file.friction,
        toe_off_threshold_n: file.toe_off_threshold_n,
        toe_off_confirm_s: file.toe_off_confirm_s,
        flight_limit_stiffness_nm_per_rad: file.flight_limit_stiffness_nm_per_rad,
        flight_limit_damping_nms_per_rad: file.flight_limit_damping_nms_per_rad,
        gravity_m_s2: file.gravity_m_s2,
        integration: file.integration,
        search_bounds: file.search_bounds,
        optimize_bounds: file.optimize_bounds,
        match_score: file.match_score,
        match_scales: file.match_scales,
        measured_grf: file
            .measured_grf
            .map(|rel| scene_dir(path).join(rel).to_string_lossy().into_owned()),
        targets: file.targets,
        tendons: file.tendons,
        measurement: file.measurement,
        half_squat: file.half_squat,
    };
    // Validate what the file says before overrides, so that errors name the file.
    validate_scene(&scene).map_err(|(field, message)| Error::Invalid {
        path: path.to_path_buf(),
        field,
        message,
    })?;
    apply_overrides_in_place(&mut scene, overrides)?;
    Ok(scene)
}

/// A loaded scene with `overrides` applied, validated after each as when loading: the base
/// stays as it was. Changes to a scene held in memory (the server's), with no file read
/// unless an override names one ([`Override::Subject`]).
pub fn apply_overrides(base: &Scene, overrides: &[Override]) -> Result<Scene> {
    let mut scene = base.clone();
    apply_overrides_in_place(&mut scene, overrides)?;
    Ok(scene)
}

fn apply_overrides_in_place(scene: &mut Scene, overrides: &[Override]) -> Result<()> {
    // Validate after each override, so that an impossible value names the override that set it.
    for o in overrides {
        apply_override(scene, o)?;
        validate_scene(scene).map_err(|(field, message)| Error::Override {
            what: o.to_string(),
            message: format!("{field}: {message}"),
        })?;
    }
    Ok(())
}

/// Reads and validates a subject file (errors name the file and the field).
pub fn load_subject(path: &Path) -> Result<Subject> {
    parse_subject(path, &read(path)?)
}

/// Parses and validates a subject from RON text; `path` names it in errors.
pub fn parse_subject(path: &Path, text: &str) -> Result<Subject> {
    let s: Subject = parse(path, text)?;
    validate_subject(&s).map_err(|(field, message)| Error::Invalid {
        path: path.to_path_buf(),
        field,
        message,
    })?;
    Ok(s)
}

/// Reads, merges, overrides and validates a scene file; when no file of that path exists,
/// a shipped scene of that name ([`shipped::scene`]: `sj_50kg`, `sj_50kg.ron`,
/// `scenes/sj_50kg.ron`), its errors naming it `scenes/sj_50kg.ron`. A bare name that is
/// neither is an [`Error::UnknownScene`] listing the shipped scenes.
pub fn load_scene(path: &Path, overrides: &[Override]) -> Result<Scene> {
    if !path.exists() {
        if let Some(s) = shipped::scene(path) {
            return load_shipped(s, overrides);
        }
    }
    let text = std::fs::read_to_string(path).map_err(|source| {
        if shipped::is_bare_name(path) && source.kind() == std::io::ErrorKind::NotFound {
            Error::UnknownScene {
                path: path.to_path_buf(),
                source,
                shipped: shipped::names().collect::<Vec<_>>().join(", "),
            }
        } else {
            Error::Io {
                path: path.to_path_buf(),
                source,
            }
        }
    })?;
    parse_scene(path, &text, overrides)
}

/// Merges, overrides and validates a shipped scene; its subject file is the shipped one.
pub fn load_shipped(s: shipped::ShippedScene, overrides: &[Override]) -> Result<Scene> {
    parse_scene_with(&s.path(), s.text, overrides, &|_, rel| {
        s.subject(rel).map(str::to_string).ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "no shipped subject file of that name",
            )
        })
    })
}

/// A measured vertical GRF curve: (time relative to toe-off, s; force, N), in time order.
pub type GrfCurve = Vec<(f64, f64)>;

/// Reads the scene's measured GRF curve, if it names one: a CSV with a header row and the
/// columns `t` (s, relative to toe-off) and `grf_y` (N), times strictly increasing.
pub fn load_measured_grf(scene: &Scene) -> Result<Option<GrfCurve>> {
    let Some(path) = &scene.measured_grf else {
        return Ok(None);
    };
    let path = Path::new(path);
    let bad = |line: usize, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        col: 1,
        message,
    };
    let text = read(path)?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let headers = reader.headers().map_err(|e| bad(1, e.to_string()))?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h.trim() == name)
            .ok_or_else(|| {
                bad(
                    1,
                    format!("no column `{name}` (the columns must be t, grf_y)"),
                )
            })
    };
    let (it, ig) = (col("t")?, col("grf_y")?);
    let mut curve: GrfCurve = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| bad(line, e.to_string()))?;
        let num = |j: usize, name: &str| -> Result<f64> {
            let v: f64 = record
                .get(j)
                .unwrap_or("")
                .trim()
                .parse()
                .map_err(|_| bad(line, format!("`{name}` is not a number")))?;
            if !v.is_finite() {
                return Err(bad(line, format!("`{name}` is not finite")));
            }
            Ok(v)
        };
        let (t, f) = (num(it, "t")?, num(ig, "grf_y")?);
        if let Some(&(t_prev, _)) = curve.last() {
            if t <= t_prev {
                return Err(bad(line, format!("t = {t} does not increase")));
            }
        }
        curve.push((t, f));
    }
    if curve.len() < 2 {
        return Err(bad(1, "needs at least two samples".into()));
    }
    Ok(Some(curve))
}

/// The directory a scene path refers to for relative files.
pub fn scene_dir(path: &Path) -> PathBuf {
    path.parent().unwrap_or(Path::new(".")).to_path_buf()
}

/// A loaded scene as RON text, with its subject written out inline: a file `squatjump run`
/// reads back to the same scene.
pub fn to_ron(scene: &Scene) -> Result<String> {
    scene_to_ron(
        scene,
        SubjectSource::Inline(Box::new(scene.subject.clone())),
    )
}

/// A loaded scene as RON text whose subject is the file `subject_file` beside it (written by
/// [`subject_to_ron`]): a calibration's condition scenes, which share one subject.
pub fn to_ron_with_subject_file(scene: &Scene, subject_file: &str) -> Result<String> {
    scene_to_ron(scene, SubjectSource::File(subject_file.to_string()))
}

/// A subject as the RON text of a subject file.
pub fn subject_to_ron(subject: &Subject) -> Result<String> {
    ron::ser::to_string_pretty(subject, ron::ser::PrettyConfig::default())
        .map_err(|e| Error::internal(format!("subject as RON: {e}")))
}

fn scene_to_ron(scene: &Scene, subject: SubjectSource) -> Result<String> {
    let file: SceneFile = SceneOf {
        name: scene.name.clone(),
        subject,
        barbell: scene.barbell,
        start_posture: scene.start_posture,
        torque_model: scene.torque_model,
        activation: scene.activation,
        hold_s: scene.hold_s,
        contact: scene.contact.clone(),
        contact_settings: scene.contact_settings.clone(),
        friction: scene.friction,
        toe_off_threshold_n: scene.toe_off_threshold_n,
        toe_off_confirm_s: scene.toe_off_confirm_s,
        flight_limit_stiffness_nm_per_rad: scene.flight_limit_stiffness_nm_per_rad,
        flight_limit_damping_nms_per_rad: scene.flight_limit_damping_nms_per_rad,
        gravity_m_s2: scene.gravity_m_s2,
        integration: scene.integration,
        search_bounds: scene.search_bounds,
        optimize_bounds: scene.optimize_bounds,
        match_score: scene.match_score.clone(),
        match_scales: scene.match_scales,
        measured_grf: scene.measured_grf.clone(),
        targets: scene.targets,
        tendons: scene.tendons,
        measurement: scene.measurement,
        half_squat: scene.half_squat,
    };
    ron::ser::to_string_pretty(&file, ron::ser::PrettyConfig::default())
        .map_err(|e| Error::internal(format!("scene as RON: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barbell_inertia_matches_spec_table() {
        // docs/model.md §4: +25 kg -> 0.0223, +50 kg -> 0.4398 (bar 0.00625 + plates).
        let b25 = Barbell::for_load(25.0, 0.6).unwrap();
        assert!((b25.inertia_kg_m2 - 0.0223).abs() < 1e-4, "{b25:?}");
        let b50 = Barbell::for_load(50.0, 0.6).unwrap();
        assert!((b50.inertia_kg_m2 - 0.4398).abs() < 1e-4, "{b50:?}");
        let b10 = Barbell::for_load(10.0, 0.6).unwrap();
        assert!((b10.inertia_kg_m2 - 0.5 * 10.0 * 0.025 * 0.025).abs() < 1e-12);
        assert!(Barbell::for_load(0.0, 0.6).is_none());
    }
}
