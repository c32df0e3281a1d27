//! The runs other writers stored while this process ran: the workers skip them, and a commit
//! drops those it had computed too.

use std::collections::HashSet;
use std::sync::RwLock;

use crate::id::RunId;

/// The runs this process may compute (`wanted`), and those of them that other writers have
/// stored (`found`). Every part the writer reads notes the wanted runs it holds; a run is made
/// wanted before the caller looks for it in the dataset, so whatever part another writer commits
/// afterwards is noted, and a commit drops every buffered run that is noted.
#[derive(Debug, Default)]
pub struct Skip {
    wanted: RwLock<HashSet<RunId>>,
    found: RwLock<HashSet<RunId>>,
}

impl Skip {
    /// Tracks the runs `wanted`.
    pub fn new(wanted: HashSet<RunId>) -> Skip {
        Skip { wanted: RwLock::new(wanted), found: RwLock::new(HashSet::new()) }
    }
    /// Adds runs to those tracked; call it before looking for them in the dataset.
    pub fn want(&self, ids: impl IntoIterator<Item = RunId>) {
        self.wanted.write().expect("not poisoned").extend(ids);
    }
    /// Whether another writer has stored run `id`.
    pub fn contains(&self, id: RunId) -> bool {
        self.found.read().expect("not poisoned").contains(&id)
    }
    /// How many runs other writers stored meanwhile.
    pub fn len(&self) -> usize {
        self.found.read().expect("not poisoned").len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Notes one run found stored (by the claims' look at the parts).
    pub(crate) fn note_stored(&self, id: RunId) {
        self.found.write().expect("not poisoned").insert(id);
    }
    /// Notes the runs of a part another writer committed: those wanted are found.
    pub(crate) fn note(&self, ids: &[RunId]) {
        let wanted = self.wanted.read().expect("not poisoned");
        let hits: Vec<RunId> = ids.iter().copied().filter(|id| wanted.contains(id)).collect();
        drop(wanted);
        if !hits.is_empty() {
            self.found.write().expect("not poisoned").extend(hits);
        }
    }
}
