//! `run-scenario report`: the thesis report ([`report::thesis`]); `run-scenario plot`: a quick
//! figure of logged fields ([`report::log_plot`]).

use std::path::PathBuf;

use runner::Error;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder of the report (report.md and figures/).
    #[arg(long, default_value = "out/report")]
    pub out: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct PlotArgs {
    /// An MCAP log written by a run (out/<scenario>/<variant>.mcap).
    pub log: PathBuf,
    /// Fields to plot, `topic.key.key`, e.g. `/object/wrench.internal_planar.f_x`.
    #[arg(required = true)]
    pub fields: Vec<String>,
    /// Output file stem (writes .png and .svg); default: beside the log.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run_report(args: &Args) -> Result<(), Error> {
    println!("{}", report::thesis::run_report(&args.out)?);
    Ok(())
}

pub fn run_plot(args: &PlotArgs) -> Result<(), Error> {
    let figure = report::log_plot::plot_fields(&args.log, &args.fields).map_err(Error::BadInput)?;
    let stem = args.out.clone().unwrap_or_else(|| {
        let name = args
            .fields
            .iter()
            .map(|f| f.trim_start_matches('/').replace(['/', '.'], "_"))
            .collect::<Vec<_>>()
            .join("+");
        args.log.with_file_name(format!(
            "{}-{name}",
            args.log
                .file_stem()
                .map_or("plot".into(), |s| s.to_string_lossy())
        ))
    });
    report::draw(&figure, &stem).map_err(Error::Figure)?;
    println!("wrote {}.png and {}.svg", stem.display(), stem.display());
    Ok(())
}
