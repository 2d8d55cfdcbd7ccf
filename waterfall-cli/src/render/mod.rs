//! `waterfall render`: PNG frames of a finished run (work in progress, owned by the rendering work).

/// Arguments of `waterfall render`.
#[derive(Debug, Clone, clap::Args)]
pub struct RenderArgs {
    /// Output folder of a finished run.
    pub run_dir: std::path::PathBuf,
}

/// Renders the frames of a finished run. Not implemented yet: returns an error saying so.
pub fn run(args: &RenderArgs) -> Result<(), String> {
    Err(format!(
        "`waterfall render` is not implemented yet (run folder {})",
        args.run_dir.display()
    ))
}
