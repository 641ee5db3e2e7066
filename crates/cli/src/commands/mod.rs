//! One module per subcommand.

pub mod bench;
pub mod cell;
pub mod gen_urdf;
pub mod model;
pub mod report;
pub mod run;
pub mod stability;
pub mod sweep;

/// Prints a report as pretty JSON.
pub(crate) fn print_json<T: serde::Serialize>(report: &T) {
    println!(
        "{}",
        serde_json::to_string_pretty(report).expect("plain numbers and strings serialise")
    );
}

/// Numbers right-aligned in columns of `width`, six decimals.
pub(crate) fn columns(v: &[f64], width: usize) -> String {
    v.iter()
        .map(|x| format!("{x:>width$.6}"))
        .collect::<Vec<_>>()
        .join(" ")
}
