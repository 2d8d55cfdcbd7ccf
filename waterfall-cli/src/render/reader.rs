//! Readers for the outputs of a finished run (`out/<scene>/`).

use std::path::{Path, PathBuf};

use super::RenderError;
use super::camera::Camera;
use super::scene::{Environment, Frame};

/// One frame of a run on disk.
#[derive(Debug, Clone)]
pub struct FrameRef {
    /// Frame number (as in `frame_000042`).
    pub number: usize,
    /// Particle file of the frame.
    pub particles: PathBuf,
    /// Cloud grid file of the frame, if any.
    pub cloud: Option<PathBuf>,
}

/// A finished run: its camera, environment and frames.
#[derive(Debug, Clone)]
pub struct Run {
    /// Run folder.
    pub dir: PathBuf,
    /// A short label (the scene name and the spray method).
    pub label: String,
    /// Camera from the resolved scene.
    pub camera: Camera,
    /// Environment built from the resolved scene.
    pub environment: Environment,
    /// Frames in order.
    pub frames: Vec<FrameRef>,
}

impl Run {
    /// Opens a run folder.
    pub fn open(dir: &Path) -> Result<Run, RenderError> {
        Err(RenderError::Format {
            path: dir.to_path_buf(),
            message: "the run output format is not readable yet".into(),
        })
    }

    /// Loads frame `i` of [`Run::frames`].
    pub fn load_frame(&self, i: usize) -> Result<Frame, RenderError> {
        Err(RenderError::Format {
            path: self.frames[i].particles.clone(),
            message: "the run output format is not readable yet".into(),
        })
    }
}
