//! `unsatdem report DIR`: write DIR/report.html from the files of a run or campaign folder.

use super::refuse;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    /// Run or campaign folder (holds summary.json, series.csv, desaturation.csv, snapshots/,
    /// campaign.csv — whichever are present).
    pub dir: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match unsatdem::output::report::write_report(&args.dir) {
        Ok(path) => {
            println!("{}", path.display());
            Ok(())
        }
        Err(e) if e.is_input_error() => Err(refuse(e)),
        Err(e) => Err(e.into()),
    }
}
