//! `unsatdem capillary` (to be built in its issue).

#[derive(clap::Args)]
pub struct Args {}

pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`capillary` is not built yet")
}
