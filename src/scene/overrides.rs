//! Command-line changes to a loaded scene (`--dt`, `--model`, `--load`, `--contact`, `--set`).

use super::*;

/// A command-line change to a loaded scene.
#[derive(Debug, Clone, PartialEq)]
pub enum Override {
    /// `--subject`: replace the scene's subject by the one in this subject file.
    Subject(PathBuf),
    /// `--dt`: the time step, s.
    Dt(f64),
    /// `--model`: the torque model.
    Model(TorqueModel),
    /// `--load`: the extra barbell load per docs/model.md §4 and §15, kg (0 = none).
    Load(f64),
    /// `--contact`: the name of a contact setting.
    Contact(String),
    /// `--set PATH=VALUE`: a dotted path into the scene and a RON value.
    Set(String),
}

impl std::fmt::Display for Override {
    /// The override as written on the command line, e.g. `--set integration.dt_s=0.001`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Override::Subject(path) => write!(f, "--subject {}", path.display()),
            Override::Dt(dt) => write!(f, "--dt {dt}"),
            Override::Model(TorqueModel::A) => write!(f, "--model a"),
            Override::Model(TorqueModel::B) => write!(f, "--model b"),
            Override::Load(kg) => write!(f, "--load {kg}"),
            Override::Contact(name) => write!(f, "--contact {name}"),
            Override::Set(expr) => write!(f, "--set {expr}"),
        }
    }
}

pub(super) fn apply_override(scene: &mut Scene, o: &Override) -> Result<()> {
    match o {
        Override::Subject(path) => scene.subject = load_subject(path)?,
        Override::Dt(dt) => scene.integration.dt_s = *dt,
        Override::Model(m) => scene.torque_model = *m,
        Override::Load(kg) => {
            if !kg.is_finite() || *kg < 0.0 {
                return Err(Error::Override {
                    what: format!("--load {kg}"),
                    message: "the load must be a finite number of kg >= 0".into(),
                });
            }
            let d = scene
                .barbell
                .map_or(DEFAULT_BARBELL_DISTANCE_M, |b| b.distance_from_hip_m);
            scene.barbell = Barbell::for_load(*kg, d);
        }
        Override::Contact(name) => {
            if !scene.contact_settings.contains_key(name) {
                return Err(Error::Override {
                    what: format!("--contact {name}"),
                    message: format!(
                        "no contact setting of that name; this scene has: {}",
                        scene
                            .contact_settings
                            .keys()
                            .cloned()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                });
            }
            scene.contact = name.clone();
        }
        Override::Set(expr) => set_path(scene, expr)?,
    }
    Ok(())
}

/// Applies `PATH=VALUE`: a dotted path into the scene (`integration.dt_s`,
/// `subject.thighs.mass_kg`, `activation.timing.hip.ramp_s`, `contact_settings.soft`) and a
/// value in RON syntax (`0.0005`, `Some((mass_kg: 30.0, ...))`, `Soft(natural_frequency_hz:
/// 20.0, damping_ratio: 1.0)`).
pub(super) fn set_path(scene: &mut Scene, expr: &str) -> Result<()> {
    let err = |message: String| Error::Override {
        what: format!("--set {expr}"),
        message,
    };
    let (path, value) = expr
        .split_once('=')
        .ok_or_else(|| err("expected PATH=VALUE".into()))?;
    let path = path.trim();
    let keys: Vec<&str> = path.split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(err("empty component in the path".into()));
    }
    // Work on a JSON value of the scene (lossless for f64 and enum tags): navigate by field
    // names, replace, and read it back typed, so serde checks types and variants as for a file.
    let mut root = serde_json::to_value(&*scene).map_err(|e| err(e.to_string()))?;
    let new = ron_value_to_json(value.trim())
        .map_err(|m| err(format!("value `{}`: {m}", value.trim())))?;
    let mut slot = &mut root;
    for (i, key) in keys.iter().enumerate() {
        let here = if i == 0 {
            "the scene".to_string()
        } else {
            format!("`{}`", keys[..i].join("."))
        };
        let map = match slot {
            serde_json::Value::Object(m) => m,
            _ => return Err(err(format!("{here} has no fields"))),
        };
        slot = map
            .get_mut(*key)
            .ok_or_else(|| err(format!("no field `{key}` in {here}")))?;
    }
    *slot = new;
    *scene = serde_json::from_value(root).map_err(|e| err(e.to_string()))?;
    Ok(())
}

/// The number at a dotted path into the scene (`subject.foot_contact.stiffness`), or why
/// there is none: what a calibration's shared parameter starts from.
pub fn value_at(scene: &Scene, path: &str) -> std::result::Result<f64, String> {
    let mut root = serde_json::to_value(scene).map_err(|e| e.to_string())?;
    let slot = json_slot_mut(&mut root, path)?;
    slot.as_f64()
        .ok_or_else(|| format!("`{path}` is not a number in the scene (it is {slot})"))
}

/// The scene with each dotted path set to its number, in one pass (not validated): a
/// calibration's shared parameters put into one of its conditions.
pub fn with_values(scene: &Scene, values: &[(&str, f64)]) -> std::result::Result<Scene, String> {
    let mut root = serde_json::to_value(scene).map_err(|e| e.to_string())?;
    for (path, value) in values {
        let number = serde_json::Number::from_f64(*value)
            .ok_or_else(|| format!("`{path}`: {value} is not a finite number"))?;
        let slot = json_slot_mut(&mut root, path)?;
        if !slot.is_number() {
            return Err(format!(
                "`{path}` is not a number in the scene (it is {slot})"
            ));
        }
        *slot = serde_json::Value::Number(number);
    }
    serde_json::from_value(root).map_err(|e| e.to_string())
}

/// The value at a dotted path of a scene's JSON.
fn json_slot_mut<'v>(
    root: &'v mut serde_json::Value,
    path: &str,
) -> std::result::Result<&'v mut serde_json::Value, String> {
    let mut slot = root;
    for key in path.split('.') {
        slot = slot
            .get_mut(key)
            .ok_or_else(|| format!("no field `{key}` on the path `{path}`"))?;
    }
    Ok(slot)
}

/// Reads a RON value into JSON. RON's self-describing parse drops enum variant names, so a
/// bare `Name` (unit variant) or `Name(...)` (struct variant) at the top is handled here;
/// `Some(..)`, `None`, numbers, strings, lists, maps and plain structs go through RON.
pub(super) fn ron_value_to_json(text: &str) -> std::result::Result<serde_json::Value, String> {
    let is_ident = |s: &str| {
        s.chars().next().is_some_and(|c| c.is_ascii_uppercase())
            && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    let parse = |t: &str| {
        ron::from_str::<serde_json::Value>(t)
            .map_err(|e| format!("{} (column {})", e.code, e.span.start.col))
    };
    let bare_word = text.chars().next().is_some_and(|c| c.is_ascii_lowercase())
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if bare_word && text != "true" && text != "false" {
        return Err(
            "not a RON value (a number needs digits, a string double quotes, an enum \
                    variant its capitalised name, e.g. `Release`)"
                .into(),
        );
    }
    // An empty struct, all fields at their defaults (`measurement=Some(())`): RON reads `()`
    // as the unit, which JSON would make `null` (and an option `None`).
    let bare: String = text.split_whitespace().collect();
    if matches!(bare.as_str(), "()" | "Some(())") {
        return Ok(serde_json::Value::Object(serde_json::Map::new()));
    }
    if is_ident(text) && text != "None" {
        return Ok(serde_json::Value::String(text.to_string()));
    }
    if let Some(open) = text.find('(') {
        let name = text[..open].trim();
        if is_ident(name) && name != "Some" && text.ends_with(')') {
            let inner = parse(&text[open..])?;
            let mut m = serde_json::Map::new();
            m.insert(name.to_string(), inner);
            return Ok(serde_json::Value::Object(m));
        }
    }
    parse(text)
}
