//! The buffers of one evaluation and the pool that lends them to the next ones (memory only,
//! never a value).

use super::C64;
use crate::model::beam::BeamWork;
use crate::model::muscle::{SampleScratch, Station};
use crate::model::shape::Section;
use std::sync::Mutex;

/// The buffers of one evaluation (node distributions, the beam's, the muscle sampling's). They
/// only grow, and every entry an evaluation reads it has written first, so a reused workspace
/// gives the same bits as a fresh one (tested).
#[derive(Debug, Default)]
pub(super) struct Workspace {
    pub(super) sections: Vec<Section>,
    pub(super) area: Vec<f64>,
    pub(super) added: Vec<f64>,
    pub(super) inertia: Vec<f64>,
    pub(super) height: Vec<f64>,
    pub(super) width: Vec<f64>,
    pub(super) perimeter: Vec<f64>,
    pub(super) h: Vec<C64>,
    pub(super) hs: Vec<C64>,
    pub(super) hss: Vec<C64>,
    pub(super) beam: BeamWork,
    pub(super) moment: Vec<C64>,
    pub(super) stations: Vec<Station>,
    pub(super) muscle_scratch: SampleScratch,
    pub(super) refine_scratch: Vec<f64>,
    pub(super) mu_node: Vec<f64>,
    pub(super) vr_node: Vec<f64>,
    pub(super) p_musc_node: Vec<f64>,
    pub(super) p_mech_node: Vec<f64>,
    pub(super) eta_node: Vec<f64>,
    pub(super) visc: Vec<f64>,
}

/// Workspaces not in use. An evaluation takes one (or makes a new one) and gives it back, so
/// concurrent evaluations never share one; only the memory is reused, never a value.
#[derive(Debug, Default)]
pub(super) struct WorkspacePool(Mutex<Vec<Workspace>>);

impl WorkspacePool {
    pub(super) fn take(&self) -> Workspace {
        let mut free = self.0.lock().unwrap_or_else(|e| e.into_inner());
        free.pop().unwrap_or_default()
    }

    pub(super) fn give(&self, ws: Workspace) {
        let mut free = self.0.lock().unwrap_or_else(|e| e.into_inner());
        free.push(ws);
    }
}

impl Clone for WorkspacePool {
    /// A clone starts empty: buffers are not worth copying.
    fn clone(&self) -> Self {
        Self::default()
    }
}
