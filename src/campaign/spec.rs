//! The campaign file (TOML): a base scenario, stage templates, sample-density presets and the matrix axes.
//! Everything is checked here or in the plan before any job starts; messages name the key as written.

use super::CampaignError;
use super::toml_path::{get_path, merge, set_path};
use crate::scenario::{Desaturation, Scenario, StageKind};
use crate::units::{Dimension, parse_quantity};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Where an axis splits the job tree: the first job kind whose scenario it changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Level {
    /// `sample.*`, `material.*`, `dem.*`, `output.*`, `prepare.*`: one preparation per value.
    Prepare,
    /// `consolidate.*`: one consolidation per value.
    Consolidate,
    /// `capillary.*`, `pm.*`, `triaxial.*`: one test per value. The preparations and consolidations of
    /// a campaign run dry (suction 0), where these sections do not act.
    Test,
}

/// One more matrix axis over any scenario field, by dotted path.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Dotted path of the scenario field, e.g. `triaxial.strain_rate`.
    pub path: String,
    /// Where the axis splits the job tree.
    pub level: Level,
    /// Its values, in file order.
    pub values: Vec<Value>,
}

impl Axis {
    /// The stage kind the path addresses (`prepare`, `consolidate`, `triaxial`), or None for a scenario
    /// section.
    pub fn stage(&self) -> Option<StageKind> {
        let first = self.path.split('.').next().unwrap_or_default();
        MATRIX_STAGES.into_iter().find(|k| k.as_str() == first)
    }
}

/// The triaxial test matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// Density names, in file order.
    pub density: Vec<String>,
    /// Confining stresses (Pa), in file order.
    pub sigma3: Vec<f64>,
    /// Suctions (Pa), in file order.
    pub suction: Vec<f64>,
    /// More axes over any scenario field.
    pub axes: Vec<Axis>,
}

/// The desaturation test the campaign asks for (model.md §5.3): one density, at a net stress.
#[derive(Debug, Clone, PartialEq)]
pub struct DesatSpec {
    /// Density preset of the sample.
    pub density: String,
    /// Net stress (Pa): also the consolidation pressure it starts from.
    pub net_stress: f64,
}

/// Stage fields shared by every job of a kind.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Templates {
    /// `prepare` stage fields.
    pub prepare: Table,
    /// `consolidate` stage fields.
    pub consolidate: Table,
    /// `triaxial` stage fields.
    pub triaxial: Table,
    /// `desaturation` stage fields.
    pub desaturation: Table,
}

/// A parsed, checked campaign file.
#[derive(Debug, Clone, PartialEq)]
pub struct CampaignSpec {
    /// Campaign name (the file stem without a `name` key).
    pub name: String,
    /// The file, for messages.
    pub origin: String,
    /// Scenario sections every job starts from (no `stages`, no `name`).
    pub base: Table,
    /// Stage fields shared by every job of a kind.
    pub templates: Templates,
    /// Density presets (prepare-stage fields), built-in `dense` and `loose` included.
    pub densities: Vec<(String, Table)>,
    /// The triaxial test matrix, if any.
    pub matrix: Option<Matrix>,
    /// The desaturation test, if any.
    pub desaturation: Option<DesatSpec>,
}

/// The stages whose fields a campaign's templates and matrix axes set.
const MATRIX_STAGES: [StageKind; 3] = [
    StageKind::Prepare,
    StageKind::Consolidate,
    StageKind::Triaxial,
];

const TOP_KEYS: [&str; 8] = [
    "name",
    "base",
    StageKind::Prepare.as_str(),
    StageKind::Consolidate.as_str(),
    StageKind::Triaxial.as_str(),
    StageKind::Desaturation.as_str(),
    "densities",
    "matrix",
];

/// Scenario sections a base may hold and the level a matrix axis over them splits at.
const SECTIONS: [(&str, Level); 9] = [
    ("sample", Level::Prepare),
    ("material", Level::Prepare),
    ("dem", Level::Prepare),
    ("output", Level::Prepare),
    (StageKind::Prepare.as_str(), Level::Prepare),
    (StageKind::Consolidate.as_str(), Level::Consolidate),
    ("capillary", Level::Test),
    ("pm", Level::Test),
    (StageKind::Triaxial.as_str(), Level::Test),
];

/// Fields the campaign sets itself, with the key that sets them.
const GENERATED: [(&str, &str); 7] = [
    ("consolidate.pressure", "matrix.sigma3"),
    ("triaxial.sigma3", "matrix.sigma3"),
    ("triaxial.suction", "matrix.suction"),
    ("capillary.suction", "matrix.suction"),
    (
        "sample.from",
        "the job tree (each job branches from its parent)",
    ),
    ("prepare.type", "the job kind"),
    ("consolidate.type", "the job kind"),
];

fn invalid(origin: &str, message: impl Into<String>) -> CampaignError {
    CampaignError::Invalid {
        origin: origin.to_string(),
        message: message.into(),
    }
}

fn table<'a>(origin: &str, key: &str, v: &'a Value) -> Result<&'a Table, CampaignError> {
    v.as_table()
        .ok_or_else(|| invalid(origin, format!("`{key}` must be a table")))
}

/// A pressure from a number (Pa) or a unit string.
pub fn pressure(origin: &str, key: &str, v: &Value) -> Result<f64, CampaignError> {
    match v {
        Value::Integer(i) => Ok(*i as f64),
        Value::Float(x) => Ok(*x),
        Value::String(s) => parse_quantity(s, Dimension::Pressure)
            .map_err(|e| invalid(origin, format!("`{key}` = {s:?}: {e}"))),
        other => Err(invalid(
            origin,
            format!("`{key}` = {other}: a pressure is a number (Pa) or a string with a unit"),
        )),
    }
}

fn check_generated(origin: &str, where_: &str, path: &str) -> Result<(), CampaignError> {
    if let Some((_, by)) = GENERATED.iter().find(|(p, _)| *p == path) {
        return Err(invalid(
            origin,
            format!("`{where_}`: set by {by}, not in a campaign file"),
        ));
    }
    Ok(())
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
}

impl CampaignSpec {
    /// Read and check a campaign file; relative paths in it are relative to its folder.
    pub fn load(path: &Path) -> Result<CampaignSpec, CampaignError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            invalid(
                &path.display().to_string(),
                format!("cannot read the campaign file: {e}"),
            )
        })?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, &path.display().to_string(), dir)
    }

    /// Parse and check campaign text; `dir` resolves relative paths.
    pub fn parse(text: &str, origin: &str, dir: &Path) -> Result<CampaignSpec, CampaignError> {
        let top: Table = toml::from_str(text).map_err(|e| invalid(origin, e.to_string()))?;
        for k in top.keys() {
            if !TOP_KEYS.contains(&k.as_str()) {
                return Err(invalid(
                    origin,
                    format!(
                        "unknown key `{k}` (expected one of {})",
                        TOP_KEYS.join(", ")
                    ),
                ));
            }
        }
        let name = match top.get("name") {
            None => Path::new(origin)
                .file_stem()
                .map_or("campaign".into(), |s| s.to_string_lossy().into_owned()),
            Some(Value::String(s)) => s.clone(),
            Some(v) => return Err(invalid(origin, format!("`name` = {v}: must be a string"))),
        };
        let (mut base, base_dir) = read_base(&top, origin, dir)?;
        let mut templates = take_templates(&mut base, origin)?;
        check_base(&mut base, origin, &base_dir)?;
        for stage in MATRIX_STAGES {
            let kind = stage.as_str();
            if let Some(v) = top.get(kind) {
                let t = table(origin, kind, v)?;
                for k in t.keys() {
                    check_generated(origin, &format!("{kind}.{k}"), &format!("{kind}.{k}"))?;
                }
                merge(templates.slot(stage), t);
            }
        }

        let desaturation = match top.get(StageKind::Desaturation.as_str()) {
            Some(v) => Some(parse_desaturation(origin, v, &mut templates.desaturation)?),
            None => None,
        };
        let densities = parse_densities(&top, origin)?;
        let matrix = match top.get("matrix") {
            None => None,
            Some(v) => Some(parse_matrix(
                origin,
                table(origin, "matrix", v)?,
                &densities,
            )?),
        };
        if let Some(d) = &desaturation
            && !densities.iter().any(|(n, _)| *n == d.density)
        {
            return Err(invalid(
                origin,
                format!(
                    "`desaturation.density` = {:?}: unknown density (define [densities.{}])",
                    d.density, d.density
                ),
            ));
        }
        if matrix.is_none() && desaturation.is_none() {
            return Err(invalid(
                origin,
                "nothing to run: give a [matrix] of triaxial tests and/or a [desaturation] test",
            ));
        }
        Ok(CampaignSpec {
            name,
            origin: origin.to_string(),
            base,
            templates,
            densities,
            matrix,
            desaturation,
        })
    }

    /// The preset of density `name`.
    pub fn density(&self, name: &str) -> Option<&Table> {
        self.densities
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t)
    }
}

/// The base scenario (inline or from its file, checked as a scenario on its own) without its name, and
/// the folder its relative paths start from.
fn read_base(top: &Table, origin: &str, dir: &Path) -> Result<(Table, PathBuf), CampaignError> {
    let (mut base, base_origin, base_dir) = match top.get("base") {
        None => (Table::new(), origin.to_string(), dir.to_path_buf()),
        Some(Value::String(file)) => {
            let path = dir.join(file);
            let text = std::fs::read_to_string(&path).map_err(|e| {
                invalid(
                    origin,
                    format!("base = {file:?}: cannot read {}: {e}", path.display()),
                )
            })?;
            let t: Table = toml::from_str(&text)
                .map_err(|e| invalid(&path.display().to_string(), e.to_string()))?;
            let d = path.parent().map_or(PathBuf::from("."), Path::to_path_buf);
            (t, path.display().to_string(), d)
        }
        Some(v) => table(origin, "base", v)
            .map(|t| (t.clone(), format!("{origin}: [base]"), dir.to_path_buf()))?,
    };
    // The base must be a valid scenario on its own (this names unknown or bad fields).
    Scenario::from_toml(&toml::to_string(&base).unwrap_or_default(), &base_origin)
        .map_err(|e| invalid(origin, format!("base: {e}")))?;
    base.remove("name");
    Ok((base, base_dir))
}

/// The base's stages, taken out of it as one template per kind.
fn take_templates(base: &mut Table, origin: &str) -> Result<Templates, CampaignError> {
    let mut templates = Templates::default();
    if let Some(stages) = base.remove("stages") {
        let list = stages.as_array().cloned().unwrap_or_default();
        let mut seen = Vec::new();
        for (k, st) in list.iter().enumerate() {
            let mut st = table(origin, &format!("base stages[{k}]"), st)?.clone();
            // The base was read as a scenario before: every stage has a known `type`.
            let kind = st
                .remove("type")
                .and_then(|v| v.as_str().and_then(StageKind::from_name))
                .ok_or_else(|| invalid(origin, format!("base stages[{k}]: no known `type`")))?;
            if seen.contains(&kind) {
                return Err(invalid(
                    origin,
                    format!("base: two `{kind}` stages; a campaign takes one template per kind"),
                ));
            }
            seen.push(kind);
            *templates.slot(kind) = st;
        }
    }
    Ok(templates)
}

/// Refuse what a campaign sets itself in the base, and make its packing path absolute.
fn check_base(base: &mut Table, origin: &str, base_dir: &Path) -> Result<(), CampaignError> {
    if let Some(v) = get_path(base, "sample.from") {
        return Err(invalid(
            origin,
            format!(
                "base: `sample.from` = {v}: a campaign prepares its own samples (start from a packing with `sample.packing`)"
            ),
        ));
    }
    if let Some(Value::String(p)) = get_path(base, "sample.packing") {
        let abs = std::path::absolute(base_dir.join(p)).unwrap_or_else(|_| base_dir.join(p));
        set_path(
            base,
            "sample.packing",
            Value::String(abs.display().to_string()),
        );
    }
    if let Some(v) = get_path(base, "capillary.suction") {
        let suction = pressure(origin, "base capillary.suction", v)?;
        if suction != 0.0 {
            return Err(invalid(
                origin,
                format!(
                    "base: `capillary.suction` = {v}: preparations and consolidations run dry; the suction of each test is `matrix.suction`"
                ),
            ));
        }
    }
    Ok(())
}

/// `[desaturation]`: its density and net stress; its other fields go into its stage template.
fn parse_desaturation(
    origin: &str,
    v: &Value,
    template: &mut Table,
) -> Result<DesatSpec, CampaignError> {
    let mut t = table(origin, StageKind::Desaturation.as_str(), v)?.clone();
    let density = match t.remove("density") {
        None => "dense".to_string(),
        Some(Value::String(s)) => s,
        Some(v) => {
            return Err(invalid(
                origin,
                format!("`desaturation.density` = {v}: must be a density name"),
            ));
        }
    };
    merge(template, &t);
    let net_stress = match template.get("net_stress") {
        Some(v) => pressure(origin, "desaturation.net_stress", v)?,
        None => Desaturation::default().net_stress.0,
    };
    if !(net_stress > 0.0 && net_stress.is_finite()) {
        return Err(invalid(
            origin,
            format!("`desaturation.net_stress` = {net_stress} Pa: must be positive"),
        ));
    }
    Ok(DesatSpec {
        density,
        net_stress,
    })
}

/// The density presets, `dense` and `loose` built in unless the file defines them.
fn parse_densities(top: &Table, origin: &str) -> Result<Vec<(String, Table)>, CampaignError> {
    let mut densities: Vec<(String, Table)> = Vec::new();
    if let Some(v) = top.get("densities") {
        for (name, preset) in table(origin, "densities", v)? {
            if !valid_name(name) {
                return Err(invalid(
                    origin,
                    format!(
                        "`densities.{name}`: a density name may hold only letters, digits, `_` and `.`"
                    ),
                ));
            }
            let t = table(origin, &format!("densities.{name}"), preset)?;
            for k in t.keys() {
                check_generated(
                    origin,
                    &format!("densities.{name}.{k}"),
                    &format!("prepare.{k}"),
                )?;
            }
            densities.push((name.clone(), t.clone()));
        }
    }
    for (name, mu) in [("dense", 0.001), ("loose", 1.0)] {
        if !densities.iter().any(|(n, _)| n == name) {
            let mut t = Table::new();
            t.insert("friction_prep".into(), Value::Float(mu));
            densities.push((name.into(), t));
        }
    }
    Ok(densities)
}

impl Templates {
    fn slot(&mut self, kind: StageKind) -> &mut Table {
        match kind {
            StageKind::Prepare => &mut self.prepare,
            StageKind::Consolidate => &mut self.consolidate,
            StageKind::Triaxial => &mut self.triaxial,
            StageKind::Desaturation => &mut self.desaturation,
        }
    }
}

fn array<'a>(origin: &str, key: &str, v: &'a Value) -> Result<&'a Vec<Value>, CampaignError> {
    let a = v.as_array().ok_or_else(|| {
        invalid(
            origin,
            format!("`{key}` = {v}: an axis is a list of values"),
        )
    })?;
    if a.is_empty() {
        return Err(invalid(
            origin,
            format!("`{key}`: empty axis (give at least one value)"),
        ));
    }
    Ok(a)
}

fn pressures(origin: &str, key: &str, v: &Value, zero_ok: bool) -> Result<Vec<f64>, CampaignError> {
    let mut out: Vec<f64> = Vec::new();
    for (k, item) in array(origin, key, v)?.iter().enumerate() {
        let p = pressure(origin, &format!("{key}[{k}]"), item)?;
        let ok = p.is_finite() && if zero_ok { p >= 0.0 } else { p > 0.0 };
        if !ok {
            return Err(invalid(
                origin,
                format!(
                    "`{key}[{k}]` = {item}: must be {}",
                    if zero_ok { "non-negative" } else { "positive" }
                ),
            ));
        }
        if let Some(j) = out.iter().position(|&q| q == p) {
            return Err(invalid(
                origin,
                format!("`{key}`: duplicate value {item} (entries {j} and {k} are both {p} Pa)"),
            ));
        }
        out.push(p);
    }
    Ok(out)
}

/// Every leaf of a table as (dotted path, value).
fn flatten(prefix: &str, t: &Table, out: &mut Vec<(String, Value)>) {
    for (k, v) in t {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(inner) => flatten(&path, inner, out),
            other => out.push((path, other.clone())),
        }
    }
}

fn parse_matrix(
    origin: &str,
    t: &Table,
    densities: &[(String, Table)],
) -> Result<Matrix, CampaignError> {
    let need = |k: &str, what: &str| {
        t.get(k)
            .ok_or_else(|| invalid(origin, format!("`matrix.{k}`: missing ({what})")))
    };
    let density = matrix_densities(
        origin,
        need(
            "density",
            "a list of density names, e.g. [\"dense\", \"loose\"]",
        )?,
        densities,
    )?;
    let sigma3 = pressures(
        origin,
        "matrix.sigma3",
        need("sigma3", "a list of confining stresses")?,
        false,
    )?;
    let suction = pressures(
        origin,
        "matrix.suction",
        need("suction", "a list of suctions")?,
        true,
    )?;
    let mut rest = Table::new();
    for (k, v) in t {
        if !["density", "sigma3", "suction"].contains(&k.as_str()) {
            rest.insert(k.clone(), v.clone());
        }
    }
    let mut flat = Vec::new();
    flatten("", &rest, &mut flat);
    let axes = flat
        .into_iter()
        .map(|(path, v)| parse_axis(origin, path, &v))
        .collect::<Result<_, _>>()?;
    Ok(Matrix {
        density,
        sigma3,
        suction,
        axes,
    })
}

/// `matrix.density`: names of known densities, each once.
fn matrix_densities(
    origin: &str,
    v: &Value,
    densities: &[(String, Table)],
) -> Result<Vec<String>, CampaignError> {
    let mut density = Vec::new();
    for (k, v) in array(origin, "matrix.density", v)?.iter().enumerate() {
        let name = v.as_str().ok_or_else(|| {
            invalid(
                origin,
                format!("`matrix.density[{k}]` = {v}: must be a density name"),
            )
        })?;
        if !densities.iter().any(|(n, _)| n == name) {
            return Err(invalid(
                origin,
                format!(
                    "`matrix.density[{k}]` = {name:?}: unknown density (built in: dense, loose; define others as [densities.{name}])"
                ),
            ));
        }
        if let Some(j) = density.iter().position(|d: &String| d == name) {
            return Err(invalid(
                origin,
                format!("`matrix.density`: duplicate value {name:?} (entries {j} and {k})"),
            ));
        }
        density.push(name.to_string());
    }
    Ok(density)
}

/// One more matrix axis, `matrix.<section>.<field> = [values]`: its level from its section.
fn parse_axis(origin: &str, path: String, v: &Value) -> Result<Axis, CampaignError> {
    let key = format!("matrix.{path}");
    let first = path.split('.').next().unwrap_or_default();
    let level = match SECTIONS.iter().find(|(s, _)| *s == first) {
        Some((_, l)) => *l,
        None if first == StageKind::Desaturation.as_str() => {
            return Err(invalid(
                origin,
                format!(
                    "`{key}`: the desaturation test has no matrix axes; set its fields in [desaturation]"
                ),
            ));
        }
        None => {
            return Err(invalid(
                origin,
                format!(
                    "`{key}`: unknown field (an axis is `<section>.<field>` with section one of {})",
                    SECTIONS.map(|s| s.0).join(", ")
                ),
            ));
        }
    };
    if !path.contains('.') {
        return Err(invalid(
            origin,
            format!("`{key}`: name a field of the section, e.g. `{path}.<field>`"),
        ));
    }
    check_generated(origin, &key, &path)?;
    let values = array(origin, &key, v)?.clone();
    for (k, item) in values.iter().enumerate() {
        if matches!(item, Value::Array(_) | Value::Table(_)) {
            return Err(invalid(
                origin,
                format!("`{key}[{k}]` = {item}: axis values must be single values"),
            ));
        }
        if let Some(j) = values[..k].iter().position(|w| w == item) {
            return Err(invalid(
                origin,
                format!("`{key}`: duplicate value {item} (entries {j} and {k})"),
            ));
        }
    }
    Ok(Axis {
        path,
        level,
        values,
    })
}
