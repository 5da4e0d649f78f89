//! `gridnav map`: a world's grid as `nav_msgs/OccupancyGrid` data (JSON), as a figure, or saved
//! as a ROS map_server map (YAML + image) that Nav2 and RViz open.

use super::{CaseArgs, OutputArgs, WorldArgs, usage};
use anyhow::Result;
use clap::ValueEnum;
use gridnav::figure::{Figure, Panel};
use gridnav::grid::{CellState, OccupancyGrid};
use gridnav::world::ros_map::{self, MapMode};
use serde_json::json;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args, Debug)]
pub struct MapArgs {
    /// A map file (Moving AI `.map` or ROS `.yaml`); the same as --map. Without one: the
    /// built-in world, or --scenario / --landmarks, rasterised at --cell with --inflate.
    #[arg(value_name = "FILE", conflicts_with = "map")]
    file: Option<PathBuf>,
    #[command(flatten)]
    world: WorldArgs,
    /// A landmark world's grid: a case's cell size and inflation, or --cell, --inflate and
    /// --shape; --start and --goal, when both are given, are drawn.
    #[command(flatten)]
    grid: CaseArgs,
    /// Print (`--json`: `costs`) and draw every cell's cost on Nav2's scale: 0 free, 1-252
    /// graded, 253 inscribed, 254 lethal, 255 unknown; with Nav2's inflation layer (0.55 m unless
    /// --inflation-radius says otherwise) around occupied cells.
    #[arg(long)]
    costmap: bool,
    /// Write the map as OUT.yaml and OUT.pgm (OUT.png in scale mode), as Nav2's map_saver does.
    #[arg(long, value_name = "OUT")]
    save: Option<PathBuf>,
    /// How --save writes values [default: a ROS map's own mode, else trinary].
    #[arg(long, value_enum, requires = "save")]
    mode: Option<ModeArg>,
    #[command(flatten)]
    output: OutputArgs,
}

#[derive(ValueEnum, Debug, Clone, Copy)]
enum ModeArg {
    /// 0 occupied, 254 free, 205 unknown.
    Trinary,
    /// Grey (100 - value) / 100, unknown transparent (PNG).
    Scale,
    /// The value itself, 255 unknown.
    Raw,
}

pub fn run(mut a: MapArgs) -> Result<ExitCode> {
    if let Some(f) = a.file.take() {
        a.world.set_map(f);
    }
    let world = a.world.world()?;
    let file = a.world.map_file()?;
    let mut grid: OccupancyGrid = match file {
        Some(f) => {
            if a.grid.sets_grid() {
                return Err(usage(
                    "a map file has its own cells: drop --case, --cell, --inflate and --shape (--robot-radius grows its walls)",
                ));
            }
            f.grid(a.world.unknown_space())
        }
        None => {
            let case = a.grid.grid_case(&world)?;
            world.grid(case.cell_m, case.inflation()?)?
        }
    };
    if let Some(layer) = a.world.grid_layer(a.costmap) {
        grid.inflate(&gridnav::grid::DistanceField::new(&grid), &layer);
    }
    let layer = a.world.inflation_layer(a.costmap);
    // The file's own values (graded ones included), with the robot-radius zone as 99.
    let mut data = match file {
        Some(f) => f.occupancy_values(),
        None => ros_map::occupancy_values(&grid),
    };
    for (v, &c) in data.iter_mut().zip(grid.costs()) {
        if c == gridnav::grid::cost::INSCRIBED {
            *v = 99;
        }
    }
    let spec = *grid.spec();
    let name = file.map_or_else(|| world.name.clone(), |f| f.file_name());
    let own_mode = match file {
        Some(gridnav::world::MapFile::Ros(m)) => m.meta.mode,
        _ => MapMode::Trinary,
    };
    let mode = match a.mode {
        Some(ModeArg::Trinary) => MapMode::Trinary,
        Some(ModeArg::Scale) => MapMode::Scale,
        Some(ModeArg::Raw) => MapMode::Raw,
        None => own_mode,
    };
    let counts = json!({
        "free": grid.count(CellState::Free),
        "occupied": grid.count(CellState::Occupied),
        "inflated": grid.count(CellState::Inflated),
        "unknown": grid.count(CellState::Unmapped) + grid.count(CellState::Unknown),
        "graded": data.iter().filter(|v| (1..=98).contains(*v)).count(),
    });
    let origin = spec.origin();
    let title = format!("{name}: {} x {} cells of {} m", spec.cols(), spec.rows(), spec.cell_m());
    if a.output.wants_figure() {
        let mut panel = Panel::new(title.clone(), grid.clone()).with_landmarks(world.landmark_points());
        if let Some((start, goal)) = a.grid.endpoints() {
            panel = panel.with_endpoints(start, goal);
        }
        let figure = a
            .world
            .label_zone(Figure::new(format!("gridnav map: {name}"), vec![panel]))
            .with_caption(world.citation());
        a.output.write_figure(&figure)?;
    }
    let saved = match &a.save {
        Some(out) => Some(ros_map::save(out, &spec, &data, mode)?),
        None => None,
    };
    if a.output.json {
        let out = json!({
            "map": name,
            "width": spec.cols(),
            "height": spec.rows(),
            "resolution": spec.cell_m(),
            "origin": [origin.x, origin.y, spec.yaw()],
            "mode": own_mode.name(),
            "robot_radius_m": a.world.robot_radius(),
            "counts": counts,
            "saved": saved.as_ref().map(|(y, i)| [y.display().to_string(), i.display().to_string()]),
            "inflation": layer,
            "data": data,
            "costs": a.costmap.then(|| grid.costs()),
        });
        println!("{}", serde_json::to_string(&out)?);
    } else {
        println!(
            "{title}, origin ({}, {}, {}): {} free, {} occupied, {} inflated, {} unknown",
            origin.x,
            origin.y,
            spec.yaw(),
            counts["free"],
            counts["occupied"],
            counts["inflated"],
            counts["unknown"]
        );
        if let Some((y, i)) = &saved {
            println!("wrote {} and {} ({} mode)", y.display(), i.display(), mode.name());
        }
    }
    Ok(ExitCode::SUCCESS)
}
