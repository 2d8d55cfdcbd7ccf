//! `waterfall charts`: accuracy-against-cost, stability and validation charts (work in progress).

pub mod font;

/// Arguments of `waterfall charts`.
#[derive(Debug, Clone, clap::Args)]
pub struct ChartsArgs {
    /// Folder the charts are written into.
    #[arg(long, default_value = "docs/charts")]
    pub out: std::path::PathBuf,
}

/// Writes the charts. Not implemented yet: returns an error saying so.
pub fn run(args: &ChartsArgs) -> Result<(), String> {
    Err(format!(
        "`waterfall charts` is not implemented yet (output {})",
        args.out.display()
    ))
}
