//! Beyond the plane: spatial-squeeze on the whole arms beside the 6-D predictor.

use super::*;

/// spatial-squeeze on both plants: the six components of the internal wrench of every variant
/// beside the 6-D predictor's.
pub(super) fn spatial_section(md: &mut String) -> Result<(), Error> {
    let mut rows = Vec::new();
    let mut order = Vec::new();
    for &plant in PlantKind::ALL {
        let (scenario, runs) = run_variants(
            "spatial-squeeze",
            &[format!("plant.kind=\"{plant}\"")],
            &[],
            None,
        )?;
        order = scenario.runs.iter().map(|r| r.name.clone()).collect();
        rows.extend(runs.into_iter().map(|(o, _)| o));
    }
    rows.sort_by_key(|o| order.iter().position(|v| *v == o.name));
    let _ = writeln!(
        md,
        "## Beyond the plane: spatial-squeeze on the whole arms\n\nThe laws of dimension 6 on both arms' six revolute joints (`arms = \"whole\"`, the slide braked): 5 mm of squeeze and 0.005 rad of twist about the object's axis, the object 0.10 m out of the plane and turned 0.2 rad about the vertical. The internal wrench `h_int` in W (N, N·m; the object's axis is W's y, compression negative), mean over the last 0.5 s, true wrenches; second line of each pair: the 6-D predictor. The rigid force loops with K_f = 3.5 do not settle, as in the plane.\n"
    );
    let _ = writeln!(
        md,
        "| variant | plant | f_x | f_y | f_z | μ_x | μ_y | μ_z | settled |\n|---|---|---|---|---|---|---|---|---|"
    );
    let six = |v: &[f64]| {
        format!(
            "{:.3} | {:.3} | {:.3} | {:.4} | {:.4} | {:.4}",
            tidy(v[0], 3),
            tidy(v[1], 3),
            tidy(v[2], 3),
            tidy(v[3], 4),
            tidy(v[4], 4),
            tidy(v[5], 4)
        )
    };
    for o in &rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} |\n| | predicted | {} | |",
            variant_cell(&o.name),
            o.plant.label(),
            six(&regulation(o)?.steady_state.internal_force_world),
            if o.settled { "yes" } else { "**no**" },
            six(&regulation(o)?.predicted.internal_force_world),
        );
    }
    let _ = writeln!(md);
    Ok(())
}
