//! The studies `graspbench merge` knows, by the kind a shard folder names: one line per
//! study in [`Registry::builtin`]. A merge reads the kind of the first shard and hands the
//! set to that study's [`merge_study`].

use super::bench::BenchStudy;
use super::crosscheck::CrossCheckStudy;
use super::lab::LabRunStudy;
use super::perception::PerceptionRunStudy;
use super::runner::merge_study;
use super::shard::shard_study;
use super::sim::SimRunStudy;
use super::study::Study;
use crate::error::{Error, Result};
use std::any::Any;
use std::path::{Path, PathBuf};

/// What a merge wrote: the study's kind and its run's output (downcast it with
/// [`Merged::get`]: a `BenchSummary`, a `SimRunOutput`, …).
pub struct Merged {
    kind: &'static str,
    output: Box<dyn Any + Send>,
}

impl Merged {
    /// The study's kind (`shard.json`'s `study`).
    pub fn kind(&self) -> &'static str {
        self.kind
    }

    /// The merged run's output, if it is a `T`.
    pub fn get<T: Any>(&self) -> Option<&T> {
        self.output.downcast_ref()
    }
}

impl std::fmt::Debug for Merged {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Merged").field("kind", &self.kind).finish_non_exhaustive()
    }
}

/// One study as a merge sees it.
#[derive(Clone, Copy)]
struct Registration {
    kind: &'static str,
    command: &'static str,
    merge: fn(&[PathBuf], &Path) -> Result<Merged>,
}

/// The studies a merge dispatches to, by kind.
#[derive(Clone, Default)]
pub struct Registry {
    studies: Vec<Registration>,
}

/// [`merge_study`] with its output boxed.
fn merge_boxed<S: Study>(shards: &[PathBuf], out: &Path) -> Result<Merged>
where
    S::Output: Send + 'static,
{
    Ok(Merged { kind: S::KIND, output: Box::new(merge_study::<S>(shards, out)?) })
}

impl Registry {
    /// Every study of graspbench.
    pub fn builtin() -> Registry {
        Registry::default()
            .with::<BenchStudy>()
            .with::<SimRunStudy>()
            .with::<LabRunStudy>()
            .with::<CrossCheckStudy>()
            .with::<PerceptionRunStudy>()
    }

    /// This registry and study `S` (it replaces a study of the same kind).
    pub fn with<S: Study>(mut self) -> Registry
    where
        S::Output: Send + 'static,
    {
        self.studies.retain(|r| r.kind != S::KIND);
        self.studies.push(Registration { kind: S::KIND, command: S::COMMAND, merge: merge_boxed::<S> });
        self
    }

    /// The command of the study of `kind`, or the kind itself when none is registered.
    fn command(&self, kind: &str) -> String {
        self.studies.iter().find(|r| r.kind == kind).map_or(kind.to_string(), |r| r.command.to_string())
    }

    /// Merges the shard folders of one sharded run, of any registered study (each
    /// `shard.json` says which), into the run folder at `out` that the unsharded run writes.
    pub fn merge(&self, shards: &[PathBuf], out: &Path) -> Result<Merged> {
        let Some(first) = shards.first() else {
            return Err(Error::InvalidParam { name: "shards".into(), value: "none".into(), expected: "at least one shard folder".into() });
        };
        let kind = shard_study(first)?;
        let Some(study) = self.studies.iter().find(|r| r.kind == kind) else {
            let known: Vec<&str> = self.studies.iter().map(|r| r.kind).collect();
            return Err(Error::Results {
                path: first.clone(),
                reason: format!("a shard of study `{kind}`, which this graspbench does not know (it knows {})", known.join(", ")),
            });
        };
        for dir in shards {
            let found = shard_study(dir)?;
            if found != kind {
                return Err(Error::Results {
                    path: dir.clone(),
                    reason: format!("a shard of `{}`, not of `{}`: merge the shards of one run", self.command(&found), study.command),
                });
            }
        }
        (study.merge)(shards, out)
    }
}
