//! The shipped scenes and subject files (`scenes/*.ron`), embedded in the library, so that
//! the binary runs them from any folder.
//!
//! A shipped scene is found by name (`sj_50kg`, `sj_50kg.ron`, `scenes/sj_50kg.ron`) when no
//! file of that path exists on disk: a path that exists on disk always wins. Errors name an
//! embedded scene by its path in the repository, `scenes/sj_50kg.ron`, and its subject
//! (`File("subject_athlete.ron")`) resolves to the embedded `scenes/subject_athlete.ron`.
//!
//! The calibrated athlete's scenes (`scenes/athlete/`, docs/model.md §20) are shipped too,
//! found as `athlete/sj_bw` and so on; their subject is the embedded `scenes/athlete/subject.ron`.

use std::path::{Path, PathBuf};

/// The folder the shipped files live in, in the repository and in error messages.
pub const DIR: &str = "scenes";

/// The scene `squatjump run` runs when given none: SJbw.
pub const DEFAULT_SCENE: &str = "sj_bw";

/// The shipped scenes: (file name, RON text).
const SCENES: [(&str, &str); 4] = [
    ("sj_bw.ron", include_str!("../../scenes/sj_bw.ron")),
    (
        "sj_bw_model_a.ron",
        include_str!("../../scenes/sj_bw_model_a.ron"),
    ),
    ("sj_25kg.ron", include_str!("../../scenes/sj_25kg.ron")),
    ("sj_50kg.ron", include_str!("../../scenes/sj_50kg.ron")),
];

/// The calibrated athlete's scenes: (path under `scenes/`, RON text).
const ATHLETE_SCENES: [(&str, &str); 3] = [
    (
        "athlete/sj_bw.ron",
        include_str!("../../scenes/athlete/sj_bw.ron"),
    ),
    (
        "athlete/sj_25kg.ron",
        include_str!("../../scenes/athlete/sj_25kg.ron"),
    ),
    (
        "athlete/sj_50kg.ron",
        include_str!("../../scenes/athlete/sj_50kg.ron"),
    ),
];

/// The shipped subject files the shipped scenes refer to: (path under `scenes/`, RON text).
const SUBJECTS: [(&str, &str); 3] = [
    (
        "subject_athlete.ron",
        include_str!("../../scenes/subject_athlete.ron"),
    ),
    (
        "subject_athlete_toe_deg.ron",
        include_str!("../../scenes/subject_athlete_toe_deg.ron"),
    ),
    (
        "athlete/subject.ron",
        include_str!("../../scenes/athlete/subject.ron"),
    ),
];

/// A shipped scene: its name and RON text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShippedScene {
    /// The name, without `.ron`: its path under `scenes/` (`sj_bw`, `athlete/sj_bw`).
    pub name: &'static str,
    /// The scene file's RON text.
    pub text: &'static str,
}

impl ShippedScene {
    /// The path that names it in errors: `scenes/NAME.ron`.
    pub fn path(&self) -> PathBuf {
        Path::new(DIR).join(format!("{}.ron", self.name))
    }

    /// The RON text of the shipped subject file `rel` (as the scene's `File(rel)` names it,
    /// beside the scene).
    pub fn subject(&self, rel: &str) -> Option<&'static str> {
        match Path::new(self.name).parent().and_then(Path::to_str) {
            Some(dir) if !dir.is_empty() => subject(&format!("{dir}/{rel}")),
            _ => subject(rel),
        }
    }
}

/// The names of the shipped scenes (`sj_bw`, `sj_bw_model_a`, `sj_25kg`, `sj_50kg`).
pub fn names() -> impl Iterator<Item = &'static str> {
    SCENES.iter().map(|(file, _)| stem(file))
}

/// The shipped scenes, in the order of [`names`].
pub fn scenes() -> impl Iterator<Item = ShippedScene> {
    SCENES.iter().map(|&(file, text)| ShippedScene {
        name: stem(file),
        text,
    })
}

/// The calibrated athlete's shipped scenes (`athlete/sj_bw`, `athlete/sj_25kg`,
/// `athlete/sj_50kg`).
pub fn athlete_scenes() -> impl Iterator<Item = ShippedScene> {
    ATHLETE_SCENES.iter().map(|&(file, text)| ShippedScene {
        name: stem(file),
        text,
    })
}

/// Every shipped scene: the published setups ([`scenes`]), then the calibrated athlete's
/// ([`athlete_scenes`]).
pub fn all_scenes() -> impl Iterator<Item = ShippedScene> {
    scenes().chain(athlete_scenes())
}

fn stem(file: &'static str) -> &'static str {
    file.strip_suffix(".ron").unwrap_or(file)
}

/// The shipped scene a name refers to: `NAME`, `NAME.ron`, `scenes/NAME` or
/// `scenes/NAME.ron`, where NAME is `sj_bw` or `athlete/sj_bw` and so on; `None` for any
/// other path.
pub fn scene(name: &Path) -> Option<ShippedScene> {
    let rest = name.strip_prefix(DIR).unwrap_or(name);
    let parts: Vec<&str> = rest
        .components()
        .map(|c| c.as_os_str().to_str())
        .collect::<Option<_>>()?;
    let joined = parts.join("/");
    let wanted = joined.strip_suffix(".ron").unwrap_or(&joined);
    all_scenes().find(|s| s.name == wanted)
}

/// Whether a path is a bare name (one component, no folder): what a shipped scene's name
/// looks like.
pub fn is_bare_name(path: &Path) -> bool {
    path.components().count() == 1 && path.parent().is_some_and(|p| p.as_os_str().is_empty())
}

/// The RON text of a shipped subject file by its path under `scenes/`
/// (`subject_athlete.ron`, `athlete/subject.ron`).
pub fn subject(file: &str) -> Option<&'static str> {
    SUBJECTS
        .iter()
        .find(|(name, _)| *name == file)
        .map(|&(_, text)| text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_scene_is_found_by_name_and_path() {
        for name in names() {
            for given in [
                name.to_string(),
                format!("{name}.ron"),
                format!("scenes/{name}"),
                format!("scenes/{name}.ron"),
            ] {
                assert_eq!(scene(Path::new(&given)).map(|s| s.name), Some(name));
            }
        }
        for s in athlete_scenes() {
            let found = scene(&Path::new(DIR).join(format!("{}.ron", s.name)));
            assert_eq!(found.map(|f| f.name), Some(s.name));
            assert!(s.subject("subject.ron").is_some(), "{}", s.name);
        }
        assert!(scene(Path::new("other/sj_bw.ron")).is_none());
        assert!(scene(Path::new("athlete/sj_75kg")).is_none());
        assert!(scene(Path::new("sj_75kg")).is_none());
        assert!(is_bare_name(Path::new("sj_75kg.ron")));
        assert!(!is_bare_name(Path::new("x/sj_75kg.ron")));
    }
}
