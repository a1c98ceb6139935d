//! `shard.json`: what a shard directory holds. The sweep it belongs to (the fields every
//! shard of one merge must share: tool version, scenario hash, back-end, seed, replicates,
//! `--set` overrides, the prepared conditions), which shard it is and the jobs it covers,
//! whether it completed (or the reason it failed), the SHA-256 of its runs, and the
//! provenance the merged manifest repeats.

use super::super::Experiment;
use super::super::output::Provenance;
use super::{Shard, Slice};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The sweep a shard belongs to. Two shards merge only if these agree.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepIdentity {
    pub version: String,
    pub scenario_sha256: String,
    pub backend: String,
    pub seed: u64,
    pub replicates: u64,
    /// `--set` overrides, by name.
    pub overrides: Vec<Pinned>,
    pub conditions: usize,
    /// One hash over every prepared condition's stream key: the sweep as this version
    /// expands and resolves it.
    pub conditions_sha256: String,
}

/// A `--set` override: the value for people, its bit pattern so it is read back exactly.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Pinned {
    pub name: String,
    pub value: f64,
    pub bits: String,
}

impl Pinned {
    pub fn new(name: &str, value: f64) -> Pinned {
        Pinned {
            name: name.to_string(),
            value,
            bits: format!("{:016x}", value.to_bits()),
        }
    }

    /// The exact value (from `bits`; `value` if the bits were lost).
    pub fn exact(&self) -> f64 {
        u64::from_str_radix(&self.bits, 16).map_or(self.value, f64::from_bits)
    }
}

impl SweepIdentity {
    /// The identity of `x`, loaded from sources whose hash is `scenario_sha256`.
    pub fn of(x: &Experiment, scenario_sha256: &str) -> SweepIdentity {
        let keys: Vec<u8> = x
            .conditions
            .iter()
            .flat_map(|c| c.key.to_le_bytes())
            .collect();
        SweepIdentity {
            version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_sha256: scenario_sha256.to_string(),
            backend: x.settings.backend.name.to_string(),
            seed: x.settings.seed,
            replicates: x.settings.replicates,
            overrides: x.pinned.iter().map(|(n, v)| Pinned::new(n, *v)).collect(),
            conditions: x.conditions.len(),
            conditions_sha256: super::super::output::sha256(&keys),
        }
    }

    /// The first way `self` differs from `other`, said as "what mine, not theirs", or None.
    pub fn difference(&self, other: &SweepIdentity) -> Option<String> {
        let pins = |s: &SweepIdentity| {
            let list: Vec<String> = s
                .overrides
                .iter()
                .map(|p| format!("{}={} [{}]", p.name, p.value, p.bits))
                .collect();
            if list.is_empty() {
                "none".to_string()
            } else {
                list.join(", ")
            }
        };
        let fields: [(&str, String, String); 7] = [
            ("swarm version", self.version.clone(), other.version.clone()),
            (
                "scenario (SHA-256 of its sources)",
                self.scenario_sha256.clone(),
                other.scenario_sha256.clone(),
            ),
            ("back-end", self.backend.clone(), other.backend.clone()),
            ("seed", self.seed.to_string(), other.seed.to_string()),
            (
                "replicates",
                self.replicates.to_string(),
                other.replicates.to_string(),
            ),
            ("--set overrides", pins(self), pins(other)),
            (
                "prepared conditions",
                format!("{} ({})", self.conditions, self.conditions_sha256),
                format!("{} ({})", other.conditions, other.conditions_sha256),
            ),
        ];
        fields
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(what, a, b)| format!("{what} {a}, not {b}"))
    }

    /// The flat (condition, replicate) jobs of the sweep.
    pub fn total_jobs(&self) -> u64 {
        self.conditions as u64 * self.replicates
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Complete,
    Failed,
}

/// The contents of `shard.json`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardManifest {
    pub tool: String,
    pub shard: Shard,
    pub status: Status,
    /// Why the shard failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub sweep: SweepIdentity,
    /// The jobs this shard covers.
    pub jobs: Slice,
    /// SHA-256 of `runs.bin` (a complete shard).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub runs_sha256: Option<String>,
    /// The scenario as the command named it, and the directory it ran in.
    pub scenario: String,
    pub cwd: String,
    /// Every source file as loaded, with its SHA-256 (the merged manifest repeats them).
    pub sources: Vec<(String, String)>,
    pub command: Vec<String>,
    pub threads: usize,
}

/// The file name.
pub const FILE: &str = "shard.json";

impl ShardManifest {
    /// The manifest of shard `shard` of `x` about to run (complete until it fails).
    pub fn new(x: &Experiment, shard: Shard, prov: &Provenance, cwd: &Path) -> ShardManifest {
        let sweep = SweepIdentity::of(x, &prov.scenario_hash);
        let jobs = shard.jobs(sweep.total_jobs());
        ShardManifest {
            tool: "swarmlang".into(),
            shard,
            status: Status::Complete,
            error: None,
            sweep,
            jobs,
            runs_sha256: None,
            scenario: prov.scenario.clone(),
            cwd: cwd.display().to_string(),
            sources: prov.sources.clone(),
            command: prov.command.clone(),
            threads: prov.threads,
        }
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a shard manifest serialises") + "\n"
    }

    /// Read `dir/shard.json`.
    pub fn read(dir: &Path) -> Result<ShardManifest, String> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|e| format!("no shard in `{}`: cannot read {FILE}: {e}", dir.display()))?;
        let m: ShardManifest = serde_json::from_str(&text)
            .map_err(|e| format!("`{}` is not a swarm shard manifest: {e}", path.display()))?;
        if m.tool != "swarmlang" {
            return Err(format!(
                "`{}` was not written by swarmlang (tool `{}`)",
                path.display(),
                m.tool
            ));
        }
        Ok(m)
    }
}
