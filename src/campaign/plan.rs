//! The job tree of a campaign (model.md §5.5, 5.6): each density prepared once, consolidated once per pressure,
//! then one job per test branching from its consolidation (`sample.from`). Every job's scenario is
//! generated, validated with `Scenario::from_toml` and identified by a hash before any job starts.

use super::CampaignError;
use super::identity::job_identity;
use super::spec::{Axis, CampaignSpec, Level};
use super::stats::REPLICATE_AXIS;
use super::toml_path::{merge, set_path};
use crate::scenario::{Scenario, StageKind};
use toml::{Table, Value};

/// A job runs one stage: its kind is the stage's.
pub type JobKind = StageKind;

/// Depth of a job in the job tree: preparation 1, consolidation 2, tests 3.
pub fn level(kind: JobKind) -> usize {
    match kind {
        JobKind::Prepare => 1,
        JobKind::Consolidate => 2,
        JobKind::Triaxial | JobKind::Desaturation => 3,
    }
}

/// One job: a one-stage scenario, run in its own folder `jobs/<name>`.
#[derive(Debug, Clone)]
pub struct Job {
    /// Unique name, also its folder under `jobs/`.
    pub name: String,
    /// The one stage it runs.
    pub kind: JobKind,
    /// Index of the job it branches from.
    pub parent: Option<usize>,
    /// Density preset of its sample.
    pub density: String,
    /// Tags of the extra matrix axes (empty without them), e.g. `update_interval2000`.
    pub variant: String,
    /// Consolidation pressure, σ3 of a test, net stress of a desaturation (Pa).
    pub pressure: Option<f64>,
    /// Suction of a triaxial test (Pa).
    pub suction: Option<f64>,
    /// (axis, value) choices of the extra axes that apply to this job.
    pub choices: Vec<(usize, usize)>,
    /// Its value on the replicate axis `sample.seed` (model.md §5.6), where the campaign has one.
    pub replicate: Option<String>,
    /// The tags of its other extra axes: the matrix cell its replicates share.
    pub cell: String,
    /// The validated scenario.
    pub scenario: Scenario,
    /// The resolved scenario (every default written out), as `scenario.toml` in the job folder.
    pub toml: String,
    /// Hash of the program version, the resolved scenario and the parent's identity.
    pub identity: String,
}

/// Every job of a campaign, parents before children.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Campaign name.
    pub name: String,
    /// The campaign file, for messages.
    pub origin: String,
    /// The jobs, parents before children.
    pub jobs: Vec<Job>,
}

/// Folder name of a pressure: kPa without trailing zeros, e.g. `100kPa`, `12.5kPa`.
pub fn kpa(p: f64) -> String {
    format!("{}kPa", p / 1e3)
}

fn sanitize(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn value_text(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The short key of each axis in job names: its last path segment, or the whole path where two axes
/// share it.
fn axis_keys(axes: &[Axis]) -> Vec<String> {
    let last = |a: &Axis| a.path.rsplit('.').next().unwrap_or_default().to_string();
    axes.iter()
        .map(|a| {
            if axes.iter().filter(|b| last(b) == last(a)).count() > 1 {
                sanitize(&a.path)
            } else {
                last(a)
            }
        })
        .collect()
}

/// Every combination of the values of `axes` (indices into the campaign's axis list), first axis slowest.
fn combinations(all: &[Axis], axes: &[usize]) -> Vec<Vec<(usize, usize)>> {
    let mut out = vec![Vec::new()];
    for &a in axes {
        let mut next = Vec::new();
        for c in &out {
            for v in 0..all[a].values.len() {
                let mut c2 = c.clone();
                c2.push((a, v));
                next.push(c2);
            }
        }
        out = next;
    }
    out
}

struct Builder<'a> {
    spec: &'a CampaignSpec,
    axes: &'a [Axis],
    keys: Vec<String>,
    jobs: Vec<Job>,
    /// `unnamed` of each job's scenario, for the duplicate check.
    contents: Vec<String>,
}

impl Builder<'_> {
    fn tags(&self, choices: &[(usize, usize)]) -> String {
        choices
            .iter()
            .map(|&(a, v)| {
                format!(
                    "{}{}",
                    self.keys[a],
                    sanitize(&value_text(&self.axes[a].values[v]))
                )
            })
            .collect::<Vec<_>>()
            .join("-")
    }

    /// Generate, validate and identify one job.
    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        name: String,
        kind: JobKind,
        parent: Option<usize>,
        density: &str,
        variant: String,
        pressure: Option<f64>,
        suction: Option<f64>,
        choices: Vec<(usize, usize)>,
        stage: Table,
    ) -> Result<usize, CampaignError> {
        let spec = self.spec;
        if let Some(j) = self.jobs.iter().find(|j| j.name == name) {
            return Err(CampaignError::Invalid {
                origin: spec.origin.clone(),
                message: format!(
                    "two jobs are named `{}`: matrix values that differ only in characters other than letters, digits and `.`",
                    j.name
                ),
            });
        }
        let t = self.scenario_table(&name, kind, parent, &choices, stage);
        let scenario = self.resolve(&t, &name, kind)?;
        let toml = scenario.to_toml();
        let parent_identity = parent.map(|p| self.jobs[p].identity.clone());
        let identity = job_identity(crate::VERSION, &toml, parent_identity.as_deref());
        let content = unnamed(&scenario);
        self.refuse_same_scenario(&name, density, parent, &choices, &content)?;
        let is_replicate = |&&(a, _): &&(usize, usize)| self.axes[a].path == REPLICATE_AXIS;
        let replicate = choices
            .iter()
            .find(is_replicate)
            .map(|&(a, v)| value_text(&self.axes[a].values[v]));
        let others: Vec<(usize, usize)> = choices
            .iter()
            .filter(|c| !is_replicate(c))
            .copied()
            .collect();
        let cell = self.tags(&others);
        self.jobs.push(Job {
            name,
            kind,
            parent,
            density: density.to_string(),
            variant,
            pressure,
            suction,
            choices,
            replicate,
            cell,
            scenario,
            toml,
            identity,
        });
        self.contents.push(content);
        Ok(self.jobs.len() - 1)
    }

    /// The scenario of a job as TOML: the base with the job's axis values, branching from its parent,
    /// with `stage` (the axis values of its kind added) as its one stage.
    fn scenario_table(
        &self,
        name: &str,
        kind: JobKind,
        parent: Option<usize>,
        choices: &[(usize, usize)],
        mut stage: Table,
    ) -> Table {
        let spec = self.spec;
        let mut t = spec.base.clone();
        t.insert(
            "name".into(),
            Value::String(format!("{}: {name}", spec.name)),
        );
        for &(a, v) in choices {
            let axis = &self.axes[a];
            let value = axis.values[v].clone();
            match axis.stage() {
                Some(k) if k == kind => {
                    let field = &axis.path[k.as_str().len() + 1..];
                    set_path(&mut stage, field, value);
                }
                Some(_) => {}
                None => set_path(&mut t, &axis.path, value),
            }
        }
        if let Some(p) = parent {
            if let Some(Value::Table(sample)) = t.get_mut("sample") {
                sample.remove("packing");
            }
            set_path(
                &mut t,
                "sample.from",
                Value::String(format!("../{}", self.jobs[p].name)),
            );
        }
        stage.insert("type".into(), Value::String(kind.as_str().into()));
        t.insert("stages".into(), Value::Array(vec![Value::Table(stage)]));
        t
    }

    /// Validate a job's scenario; a message names its stage by kind (`triaxial.sigma3`), as the campaign
    /// file does.
    fn resolve(&self, t: &Table, name: &str, kind: JobKind) -> Result<Scenario, CampaignError> {
        let spec = self.spec;
        let text = toml::to_string(t).map_err(|e| CampaignError::Other(e.to_string()))?;
        let origin = format!("{}: job {name}", spec.origin);
        Scenario::from_toml(&text, &origin).map_err(|e| CampaignError::Invalid {
            origin: spec.origin.clone(),
            message: format!(
                "job {name}: {}",
                e.to_string()
                    .replace(&format!("{origin}: "), "")
                    .replace("stages[0].", &format!("{}.", kind.as_str()))
                    .replace("stages[0]", kind.as_str())
            ),
        })
    }

    /// Refuse a job whose scenario (but for its name) another job with the same parent already has.
    fn refuse_same_scenario(
        &self,
        name: &str,
        density: &str,
        parent: Option<usize>,
        choices: &[(usize, usize)],
        content: &str,
    ) -> Result<(), CampaignError> {
        let Some(j) = self
            .jobs
            .iter()
            .zip(&self.contents)
            .find(|(j, c)| j.parent == parent && **c == content)
            .map(|(j, _)| j)
        else {
            return Ok(());
        };
        let cause = if j.density != density {
            format!(
                "densities `{}` and `{density}` are the same preparation",
                j.density
            )
        } else {
            let axis = choices
                .iter()
                .find(|c| !j.choices.contains(c))
                .map(|&(a, _)| format!("`matrix.{}`", self.axes[a].path))
                .unwrap_or_else(|| "an axis".into());
            format!("duplicate values in {axis}")
        };
        Err(CampaignError::Invalid {
            origin: self.spec.origin.clone(),
            message: format!(
                "jobs `{}` and `{name}` have the same scenario: {cause}",
                j.name
            ),
        })
    }
}

/// The resolved scenario without its name (which holds the job name).
fn unnamed(scenario: &Scenario) -> String {
    let mut scenario = scenario.clone();
    scenario.name.clear();
    scenario.to_toml()
}

fn joined(parts: &[&str]) -> String {
    parts
        .iter()
        .filter(|p| !p.is_empty())
        .copied()
        .collect::<Vec<_>>()
        .join("-")
}

fn float(x: f64) -> Value {
    Value::Float(x)
}

/// The levels of the job tree.
impl Builder<'_> {
    /// The axes that split the tree at `level`.
    fn axes_at(&self, level: Level) -> Vec<usize> {
        (0..self.axes.len())
            .filter(|&a| self.axes[a].level == level)
            .collect()
    }

    /// The tags of the choices of the axes at `level`.
    fn level_tags(&self, choices: &[(usize, usize)], level: Level) -> String {
        let at_level: Vec<_> = choices
            .iter()
            .copied()
            .filter(|&(a, _)| self.axes[a].level == level)
            .collect();
        self.tags(&at_level)
    }

    /// Level 1: one preparation per density and combination of the preparation axes.
    fn prepare_jobs(&mut self, densities: &[String]) -> Result<Vec<usize>, CampaignError> {
        let spec = self.spec;
        let mut prepares = Vec::new();
        for d in densities {
            for pc in combinations(self.axes, &self.axes_at(Level::Prepare)) {
                let tags = self.tags(&pc);
                let mut stage = spec.templates.prepare.clone();
                merge(&mut stage, spec.density(d).expect("checked in the spec"));
                let k = self.add(
                    joined(&[JobKind::Prepare.as_str(), d, &tags]),
                    JobKind::Prepare,
                    None,
                    d,
                    tags.clone(),
                    None,
                    None,
                    pc.clone(),
                    stage,
                )?;
                prepares.push(k);
            }
        }
        Ok(prepares)
    }

    /// Level 2: consolidations, once per pressure a test or the desaturation needs.
    fn consolidation_jobs(
        &mut self,
        prepares: &[usize],
    ) -> Result<Vec<(usize, f64)>, CampaignError> {
        let spec = self.spec;
        let mut consolidations: Vec<(usize, f64)> = Vec::new();
        for &p in prepares {
            let (d, ptags, pc) = {
                let j = &self.jobs[p];
                (j.density.clone(), j.variant.clone(), j.choices.clone())
            };
            let mut pressures: Vec<f64> = match &spec.matrix {
                Some(m) if m.density.contains(&d) => m.sigma3.clone(),
                _ => Vec::new(),
            };
            if let Some(ds) = &spec.desaturation
                && ds.density == d
                && !pressures.contains(&ds.net_stress)
            {
                pressures.push(ds.net_stress);
            }
            for &s3 in &pressures {
                for cc in combinations(self.axes, &self.axes_at(Level::Consolidate)) {
                    let ctags = self.tags(&cc);
                    let mut stage = spec.templates.consolidate.clone();
                    stage.insert("pressure".into(), float(s3));
                    let choices = [pc.clone(), cc].concat();
                    let k = self.add(
                        joined(&[JobKind::Consolidate.as_str(), &d, &ptags, &kpa(s3), &ctags]),
                        JobKind::Consolidate,
                        Some(p),
                        &d,
                        joined(&[&ptags, &ctags]),
                        Some(s3),
                        None,
                        choices,
                        stage,
                    )?;
                    consolidations.push((k, s3));
                }
            }
        }
        Ok(consolidations)
    }

    /// Level 3: the triaxial tests and the desaturation test that branch from consolidation `c` at `s3`.
    fn test_jobs(&mut self, c: usize, s3: f64) -> Result<(), CampaignError> {
        let spec = self.spec;
        let (d, cvariant, cchoices) = {
            let j = &self.jobs[c];
            (j.density.clone(), j.variant.clone(), j.choices.clone())
        };
        let ptags = self.level_tags(&cchoices, Level::Prepare);
        let ctags = self.level_tags(&cchoices, Level::Consolidate);
        if let Some(m) = &spec.matrix
            && m.density.contains(&d)
            && m.sigma3.contains(&s3)
        {
            for &suction in &m.suction {
                for tc in combinations(self.axes, &self.axes_at(Level::Test)) {
                    let ttags = self.tags(&tc);
                    let mut stage = spec.templates.triaxial.clone();
                    stage.insert("sigma3".into(), float(s3));
                    stage.insert("suction".into(), float(suction));
                    let choices = [cchoices.clone(), tc].concat();
                    self.add(
                        joined(&[
                            JobKind::Triaxial.as_str(),
                            &d,
                            &ptags,
                            &kpa(s3),
                            &ctags,
                            &format!("s{}", kpa(suction)),
                            &ttags,
                        ]),
                        JobKind::Triaxial,
                        Some(c),
                        &d,
                        joined(&[&cvariant, &ttags]),
                        Some(s3),
                        Some(suction),
                        choices,
                        stage,
                    )?;
                }
            }
        }
        if let Some(ds) = &spec.desaturation
            && ds.density == d
            && ds.net_stress == s3
        {
            let mut stage = spec.templates.desaturation.clone();
            stage.insert("net_stress".into(), float(s3));
            self.add(
                joined(&[JobKind::Desaturation.as_str(), &d, &ptags, &kpa(s3), &ctags]),
                JobKind::Desaturation,
                Some(c),
                &d,
                cvariant.clone(),
                Some(s3),
                None,
                cchoices.clone(),
                stage,
            )?;
        }
        Ok(())
    }
}

impl Plan {
    /// Expand a campaign into its jobs and check every one of them.
    pub fn new(spec: &CampaignSpec) -> Result<Plan, CampaignError> {
        let no_axes = Vec::new();
        let axes = spec.matrix.as_ref().map_or(&no_axes, |m| &m.axes);
        let mut b = Builder {
            spec,
            axes,
            keys: axis_keys(axes),
            jobs: Vec::new(),
            contents: Vec::new(),
        };
        let mut densities: Vec<String> = spec
            .matrix
            .as_ref()
            .map_or(Vec::new(), |m| m.density.clone());
        if let Some(d) = &spec.desaturation
            && !densities.contains(&d.density)
        {
            densities.push(d.density.clone());
        }
        let prepares = b.prepare_jobs(&densities)?;
        let consolidations = b.consolidation_jobs(&prepares)?;
        for &(c, s3) in &consolidations {
            b.test_jobs(c, s3)?;
        }
        // Generated level by level: parents come before their children.
        let jobs = b.jobs;
        Ok(Plan {
            name: spec.name.clone(),
            origin: spec.origin.clone(),
            jobs,
        })
    }

    /// Index of the job named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.jobs.iter().position(|j| j.name == name)
    }

    /// The jobs that branch from job `k`, directly or not.
    pub fn descendants(&self, k: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut frontier = vec![k];
        while let Some(p) = frontier.pop() {
            for (c, j) in self.jobs.iter().enumerate() {
                if j.parent == Some(p) {
                    out.push(c);
                    frontier.push(c);
                }
            }
        }
        out.sort_unstable();
        out
    }

    /// Jobs per level (1, 2, 3), in plan order.
    pub fn levels(&self) -> Vec<Vec<usize>> {
        let mut out = vec![Vec::new(); 3];
        for (k, j) in self.jobs.iter().enumerate() {
            out[level(j.kind) - 1].push(k);
        }
        out.retain(|l| !l.is_empty());
        out
    }
}
