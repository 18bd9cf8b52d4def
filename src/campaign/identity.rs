//! What makes parts parts of one campaign: the tool's version, the scenario file's bytes, every
//! set the controllers run on (the single tube and each family member, hashed in canonical
//! JSON, so a set synthesised on the fly is covered as a set file is), and the options that
//! change results (the campaign's trial count, the controllers, `--monitor-restart`). Each is
//! a SHA-256; the campaign's id is the SHA-256 of them all.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// The identity of a campaign.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Identity {
    /// SHA-256 (hex) of every field below.
    pub id: String,
    /// `tubesynth <version>`.
    pub tool: String,
    /// The scenario's name.
    pub scenario: String,
    /// SHA-256 of the scenario file.
    pub scenario_sha256: String,
    /// SHA-256 of each set in use, in canonical JSON: the single tube, then the family's members.
    pub sets_sha256: Vec<String>,
    /// Trials of the whole campaign.
    pub trials: usize,
    /// The controllers run on every trial, in order.
    pub controllers: Vec<String>,
    /// `--monitor-restart`.
    pub monitor_restart: bool,
}

/// SHA-256 of `bytes`, in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Identity {
    /// Of the given parts; `sets` are the canonical texts of the sets in use.
    pub fn new(
        scenario: &str,
        scenario_bytes: &[u8],
        sets: &[String],
        trials: usize,
        controllers: Vec<String>,
        monitor_restart: bool,
    ) -> Self {
        let mut me = Self {
            id: String::new(),
            tool: format!("tubesynth {}", env!("CARGO_PKG_VERSION")),
            scenario: scenario.into(),
            scenario_sha256: sha256_hex(scenario_bytes),
            sets_sha256: sets.iter().map(|s| sha256_hex(s.as_bytes())).collect(),
            trials,
            controllers,
            monitor_restart,
        };
        me.id = me.digest();
        me
    }

    fn digest(&self) -> String {
        let body = Self {
            id: String::new(),
            ..self.clone()
        };
        sha256_hex(
            serde_json::to_string(&body)
                .expect("an identity serialises")
                .as_bytes(),
        )
    }

    /// The id matches the fields (the part was not edited by hand).
    pub fn is_consistent(&self) -> bool {
        self.id == self.digest()
    }

    /// The first component in which `other` differs from `self`: (name, other's, self's).
    pub fn difference(&self, other: &Self) -> Option<(String, String, String)> {
        let pairs = [
            ("the tool version", other.tool.clone(), self.tool.clone()),
            (
                "the scenario file",
                format!("{} {}", other.scenario, short(&other.scenario_sha256)),
                format!("{} {}", self.scenario, short(&self.scenario_sha256)),
            ),
            (
                "the set files",
                sets(&other.sets_sha256),
                sets(&self.sets_sha256),
            ),
            (
                "the campaign's trial count",
                other.trials.to_string(),
                self.trials.to_string(),
            ),
            (
                "the controllers",
                other.controllers.join(","),
                self.controllers.join(","),
            ),
            (
                "--monitor-restart",
                other.monitor_restart.to_string(),
                self.monitor_restart.to_string(),
            ),
        ];
        pairs
            .into_iter()
            .find(|(_, a, b)| a != b)
            .map(|(w, a, b)| (w.to_string(), a, b))
    }
}

fn short(h: &str) -> String {
    format!("sha256 {}…", &h[..h.len().min(12)])
}

fn sets(hs: &[String]) -> String {
    let v: Vec<String> = hs
        .iter()
        .map(|h| h[..h.len().min(12)].to_string())
        .collect();
    format!("[{}]", v.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_component_changes_the_id_and_is_named() {
        let a = Identity::new(
            "s",
            b"text",
            &["set".into()],
            10,
            vec!["robust".into()],
            false,
        );
        assert!(a.is_consistent());
        let b = Identity::new(
            "s",
            b"text",
            &["set2".into()],
            10,
            vec!["robust".into()],
            false,
        );
        assert_ne!(a.id, b.id);
        assert_eq!(a.difference(&b).unwrap().0, "the set files");
        let c = Identity::new(
            "s",
            b"text",
            &["set".into()],
            11,
            vec!["robust".into()],
            false,
        );
        assert_eq!(a.difference(&c).unwrap().0, "the campaign's trial count");
        assert_eq!(a.difference(&a.clone()), None);
        let mut d = a.clone();
        d.trials = 12;
        assert!(!d.is_consistent());
    }
}
