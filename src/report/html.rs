//! The report page: one section per question of the study, its figures, equations and tables,
//! every number taken from the [`Study`] that `report.json` also holds. No script, font or style
//! from outside: the folder can be copied anywhere and opened from disk.

use super::Study;
use crate::plan::Heuristic;
use std::fmt::Write;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn f(v: f64, digits: usize) -> String {
    format!("{v:.digits$}")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".into(), |v| f(v, digits))
}

fn table(head: &[&str], rows: Vec<Vec<String>>) -> String {
    let mut s = String::from("<table><thead><tr>");
    for h in head {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr></thead><tbody>");
    for row in rows {
        s.push_str("<tr>");
        for cell in row {
            let _ = write!(s, "<td>{cell}</td>");
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table>");
    s
}

fn figure(name: &str, alt: &str) -> String {
    format!(
        r#"<figure><a href="{name}.svg"><img src="{name}.png" alt="{}"></a><figcaption>{name}.png (click for SVG)</figcaption></figure>"#,
        esc(alt)
    )
}

const STYLE: &str = "body{font-family:DejaVu Sans,Verdana,sans-serif;max-width:1180px;margin:2em auto;padding:0 1em;color:#222;line-height:1.45}\
h1{font-size:1.7em}h2{margin-top:2em;border-bottom:2px solid #ddd;padding-bottom:.2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}\
th{background:#f3f3f3}td:first-child,th:first-child{text-align:left}\
pre{background:#f7f7f7;border:1px solid #e3e3e3;padding:.8em;overflow-x:auto;font-size:.95em}\
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #eee}figcaption{font-size:.8em;color:#666}\
.note{color:#555;font-size:.9em}";

/// The page.
pub fn render(study: &Study) -> String {
    let s = &study.settings;
    let mut h = String::with_capacity(64 * 1024);
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>gridnav report: {name}</title><style>{STYLE}</style></head><body>\
<h1>gridnav report: the study on {name}</h1>\
<p>{n} landmarks from {src}. Every number on this page was computed in this run (seed {seed}) and is in <a href=\"report.json\">report.json</a>; \
the coarse-versus-fine table is also <a href=\"q11.csv\">q11.csv</a>.</p>",
        name = esc(&study.world),
        n = study.landmarks,
        src = esc(&study.source),
        seed = s.seed
    );

    // Q1
    h.push_str("<h2>Q1. The grid</h2><p>Column <i>i</i> covers [xmin + i r, xmin + (i+1) r), row <i>j</i> covers [ymin + j r, ymin + (j+1) r); the upper bound belongs to the last cell. A landmark occupies the cell that contains it; with inflation ρ it also occupies every cell whose interior meets the interior of the square of half-side ρ around it.</p>");
    h.push_str(&table(
        &["grid", "cells", "cell [m]", "inflation [m]", "occupied", "inflated"],
        study
            .grids
            .iter()
            .map(|g| {
                vec![
                    esc(&g.name),
                    format!("{} x {}", g.cols, g.rows),
                    f(g.cell_m, 1),
                    f(g.inflation_m, 1),
                    g.occupied.to_string(),
                    g.inflated.to_string(),
                ]
            })
            .collect(),
    ));
    h.push_str(&figure("q1", "the coarse and the fine grid with occupied and inflated cells"));

    // Q2
    h.push_str("<h2>Q2. A* and its heuristics</h2><p>A* expands the open cell with the smallest f(n) = g(n) + h(n). With dx, dy the column and row distances to the goal, M = max(dx, dy), m = min(dx, dy) and s the cost of a straight move (1 under the unit model, r under the octile model):</p><pre>\
study      h(n) = s · sqrt(dx² + dy²) / √2\n\
chebyshev  h(n) = s · M\n\
octile     h(n) = s · (M + (√2 − 1) · m)\n\
euclidean  h(n) = s · sqrt(dx² + dy²)\n\
zero       h(n) = 0                      (Dijkstra)</pre>\
<p><b>Why the study's heuristic never overestimates.</b> Under the unit model every move costs at least 1 and changes the column and the row by at most 1, so it covers at most √2 cells of Euclidean distance: reaching a goal d = sqrt(dx² + dy²) cells away takes at least d/√2 moves, so h(n) = d/√2 ≤ h*(n). Obstacles only add cost. One move changes d by at most √2, hence h by at most 1 ≤ the move's cost: it is also consistent.</p>\
<p><b>Tighter.</b> Without obstacles the unit model needs exactly M moves, so Chebyshev distance is admissible, consistent and never below the study's (d ≤ √2 M). Under the octile model the obstacle-free cost is the octile distance itself, the tightest admissible heuristic; Euclidean, Chebyshev and the study's lie below it. Under the unit model, octile and Euclidean charge a diagonal √2 while it costs 1: they overestimate.</p>");
    for model in [s.model.name(), crate::plan::CostModel::Octile { corner_cutting: false }.name()] {
        let mut head = vec!["case".to_string()];
        let hs = Heuristic::ALL;
        for hh in &hs {
            head.push(format!("{} expanded", hh.name()));
        }
        head.push("cost".into());
        let rows = study
            .planning
            .iter()
            .map(|p| {
                let mut row = vec![esc(&p.case)];
                for hh in &hs {
                    let r = study
                        .heuristics
                        .iter()
                        .find(|r| r.case == p.case && r.model == model && r.heuristic == hh.name());
                    row.push(r.map_or("–".into(), |r| {
                        let e = r.expanded.map_or("–".into(), |e| e.to_string());
                        if r.admissible {
                            e
                        } else {
                            format!("{e} (cost {}, not admissible)", opt(r.cost, 3))
                        }
                    }));
                }
                let zero = study
                    .heuristics
                    .iter()
                    .find(|r| r.case == p.case && r.model == model && r.heuristic == "zero");
                row.push(opt(zero.and_then(|r| r.cost), 3));
                row
            })
            .collect();
        let head: Vec<&str> = head.iter().map(String::as_str).collect();
        let _ = write!(
            h,
            "<p>Nodes expanded under the <b>{}</b> model (the cost column is the optimal cost, from Dijkstra):</p>",
            esc(model)
        );
        h.push_str(&table(&head, rows));
    }

    // Q3, Q4, Q5
    let rows_for = |prefix: char| {
        study
            .planning
            .iter()
            .filter(|p| p.case.starts_with(prefix))
            .map(|p| {
                vec![
                    esc(&p.case),
                    opt(p.offline_cost, 0),
                    opt(p.offline_length_m, 2),
                    p.offline_expanded.map_or("–".into(), |e| e.to_string()),
                    opt(p.online_cost, 0),
                    f(p.online_length_m, 2),
                    p.replans.to_string(),
                    p.online_expanded.to_string(),
                    p.discovered.to_string(),
                ]
            })
            .collect::<Vec<_>>()
    };
    let head = [
        "case",
        "offline cost",
        "offline length [m]",
        "offline expanded",
        "online cost",
        "online length [m]",
        "replans",
        "online expanded",
        "obstacle cells found",
    ];
    let _ = write!(
        h,
        "<h2>Q3. Set A with the full map</h2><p>A* under the {} model with the {} heuristic on the 1 m grid.</p>",
        esc(s.model.name()),
        s.heuristic.name()
    );
    h.push_str(&figure("q3", "A* paths of set A"));
    let _ = write!(
        h,
        "<h2>Q4. Online A*</h2><p>The robot starts knowing no obstacle (unknown cells count as free). At each step it senses the cells within {} cell(s) of its own in the true map, replans from its cell to the goal on what it knows, and moves one cell. Q5 and Q7 replan from scratch, as the study does; gridnav's default online planner, D* Lite, makes the same plans at every step (of the same cost, and the shortest of the least-cost ones) with far less work (<code>gridnav bench online</code>).</p>",
        s.sense_radius
    );
    h.push_str("<h2>Q5. Online A* on set A</h2>");
    h.push_str(&figure("q5", "online A* on set A"));
    h.push_str(&replay_links(study, "q5"));
    h.push_str(&table(&head, rows_for('A')));

    // Q6, Q7
    h.push_str("<h2>Q6. The fine grid and inflation</h2>");
    let _ = write!(
        h,
        "<p>Cells of {} m; every landmark inflated by {} m. Obstacle cells on the fine grid by inflation shape:</p>",
        s.fine_cell_m, s.fine_inflation_m
    );
    h.push_str(&table(
        &["shape", "obstacle cells"],
        study.robustness.shapes.iter().map(|r| vec![r.shape.into(), r.obstacle_cells.to_string()]).collect(),
    ));
    h.push_str("<h2>Q7. Online A* on set B</h2>");
    h.push_str(&figure("q7", "online A* on set B"));
    h.push_str(&replay_links(study, "q7"));
    h.push_str(&table(&head, rows_for('B')));

    // Q8
    let g = s.controller.gains;
    let l = s.controller.limits;
    let _ = write!(
        h,
        "<h2>Q8. The controller</h2><p>The unicycle velocity motion model moves the robot along the exact arc of (v, ω) held for dt = {dt} s. The study's two proportional laws, with the limits applied to every command:</p><pre>\
e_d  = |target − position|,    e_θ = angle_diff(atan2(dy, dx), θ)\n\
v*   = Kv · e_d + v0           |v| ≤ {vmax} m/s,    |v − v_prev| ≤ {dv} · dt\n\
ω*   = Kw · e_θ + w0           |ω| ≤ {wmax} rad/s,  |ω − ω_prev| ≤ {dw} · dt</pre>",
        dt = s.drive.dt,
        vmax = l.v_max,
        dv = l.dv_max,
        wmax = l.omega_max,
        dw = l.domega_max
    );
    h.push_str(&table(
        &[
            "Kv [1/s]",
            "v0 [m/s]",
            "Kw [1/s]",
            "w0 [rad/s]",
            "dv_max [m/s²]",
            "dω_max [rad/s²]",
            "waypoint radius [cells]",
        ],
        vec![vec![
            g.kv.to_string(),
            g.v0.to_string(),
            g.kw.to_string(),
            g.w0.to_string(),
            l.dv_max.to_string(),
            l.domega_max.to_string(),
            s.drive.waypoint_radius_cells.to_string(),
        ]],
    ));
    h.push_str(&figure("q8", "the controller alone through five waypoints at three noise levels"));

    // Q9, Q10, Q11 single runs
    let drive_rows = |q: &str| {
        study
            .drives
            .iter()
            .filter(|r| r.question == q)
            .map(|r| {
                vec![
                    esc(&r.case),
                    r.grid.into(),
                    if r.reached {
                        "yes".into()
                    } else {
                        format!("no: {}", esc(r.failure.as_deref().unwrap_or("")))
                    },
                    f(r.time_s, 1),
                    f(r.distance_m, 2),
                    r.replans.to_string(),
                    f(r.min_clearance_m, 3),
                    f(r.time_in_occupied_s, 1),
                    f(r.time_near_landmarks_s, 1),
                ]
            })
            .collect::<Vec<_>>()
    };
    let dhead = [
        "case",
        "grid",
        "reached",
        "time [s]",
        "distance [m]",
        "replans",
        "min clearance [m]",
        "in inflated cells [s]",
        &format!("closer than {} m [s]", s.drive.safety_radius_m),
    ];
    let _ = write!(
        h,
        "<h2>Q9. Following the planned path with noise</h2><p>Set B: the path planned first online ({}, sensing as it goes) under perfect motion, then driven with noise of standard deviation {} m/s on v and {} rad/s on ω added to what is executed. The robot's position and a heading tick are drawn at every step.</p>",
        s.online_planner.title(),
        s.follow_noise.v,
        s.follow_noise.omega
    );
    h.push_str(&figure("q9", "set B driven along the planned paths"));
    h.push_str(&table(&dhead, drive_rows("q9")));
    let _ = write!(
        h,
        "<h2>Q10. Planning while driving</h2><p>Set B with noise {} m/s and {} rad/s: the robot senses, replans from the cell it is actually in, and steers to the next cell's centre; it replans on entering a cell or reaching the waypoint.</p>",
        s.drive_noise.v, s.drive_noise.omega
    );
    h.push_str(&figure("q10", "set B planned while driving"));
    h.push_str(&replay_links(study, "q10"));
    h.push_str(&table(&dhead, drive_rows("q10")));
    let _ = write!(
        h,
        "<h2>Q11. Coarse against fine</h2><p>Set A planned while driving on the fine grid ({} m cells, {} m inflation) and on the coarse grid (1 m), noise as in Q10. One run each:</p>",
        s.fine_cell_m, s.fine_inflation_m
    );
    h.push_str(&figure("q11", "set A on the fine and on the coarse grid"));
    h.push_str(&replay_links(study, "q11"));
    h.push_str(&table(&dhead, drive_rows("q11")));
    let _ = write!(
        h,
        "<p>Over {} seeds per case and grid, run as a <code>gridnav eval</code> experiment (time and distance over the runs that reached the goal, with 95 % Student t intervals; the share of runs that reach the goal and that enter an obstacle cell with 95 % Wilson intervals; clearance as the median and 5th percentile of each run's smallest):</p>",
        s.runs
    );
    let ci = |x: &Option<crate::eval::stats::Spread>, d: usize| {
        x.map_or("–".into(), |x| format!("{} [{}, {}]", f(x.mean, d), f(x.ci[0], d), f(x.ci[1], d)))
    };
    let mean = |x: &Option<crate::eval::stats::Spread>, d: usize| x.map_or("–".into(), |x| f(x.mean, d));
    let pct = |r: f64, lo: f64, hi: f64| {
        format!("{} % [{}, {}]", f(100.0 * r, 0), f(100.0 * lo, 0), f(100.0 * hi, 0))
    };
    h.push_str(&table(
        &[
            "case",
            "grid",
            "reached",
            "time [s]",
            "distance [m]",
            "clearance p50 (p5) [m]",
            "runs entering obstacle cells",
            "in obstacle cells [s]",
            &format!("closer than {} m [s]", s.drive.safety_radius_m),
            "replans",
        ],
        study
            .comparison
            .iter()
            .map(|r| {
                let m = &r.summary;
                vec![
                    esc(&r.case),
                    r.grid.into(),
                    pct(m.success_rate, m.success_ci[0], m.success_ci[1]),
                    ci(&m.time_s, 1),
                    ci(&m.distance_m, 2),
                    format!("{} ({})", f(m.clearance_p50_m, 3), f(m.clearance_p5_m, 3)),
                    pct(m.collision_rate, m.collision_ci[0], m.collision_ci[1]),
                    mean(&m.time_in_occupied_s, 2),
                    mean(&m.time_near_obstacles_s, 2),
                    mean(&m.replans, 1),
                ]
            })
            .collect(),
    ));
    h.push_str(&comparison_text(study));

    // Q12
    let r = &study.robustness;
    let _ = write!(
        h,
        "<h2>Q12. What a real robot would add</h2><p class=\"note\">Batches below: plan while driving on set B, {} seeds per setting.</p>",
        r.runs_per_setting
    );
    h.push_str("<p><b>Noisier motion.</b> Success rate and time closer than the safety radius as the noise on the executed speeds grows (a robot pushed off the grid counts as failed, in the column <i>left the map</i>):</p>");
    h.push_str(&batch_table(&r.speed_noise, "speed noise sd"));
    h.push_str("<p><b>Localisation error.</b> The study's robot always knows its pose. A pose error that accumulates each step (position noise added after every step, on top of the Q10 speed noise):</p>");
    h.push_str(&batch_table(&r.pose_noise, "position noise sd [m/step]"));
    let moves_at =
        |radius: u32| r.sensing.iter().filter(|x| x.radius == radius).map(|x| x.moves).sum::<usize>();
    let found_at =
        |radius: u32| r.sensing.iter().filter(|x| x.radius == radius).map(|x| x.discovered).sum::<usize>();
    let _ = write!(
        h,
        "<p><b>Obstacles seen only up close.</b> Online planning (no driving) on set B at three sensing radii. The robot sees every obstacle only when it is already near; with radius 1, 3 and 5 the three routes take {}, {} and {} moves in all and find {}, {} and {} obstacle cells: in these open maps the landmarks are far apart, so seeing further mostly costs more sensing and replanning work, not a shorter route.</p>",
        moves_at(1),
        moves_at(3),
        moves_at(5),
        found_at(1),
        found_at(3),
        found_at(5)
    );
    h.push_str(&table(
        &["radius [cells]", "case", "moves", "replans", "expanded", "obstacle cells found"],
        r.sensing
            .iter()
            .map(|x| {
                vec![
                    x.radius.to_string(),
                    esc(&x.case),
                    x.moves.to_string(),
                    x.replans.to_string(),
                    x.expanded.to_string(),
                    x.discovered.to_string(),
                ]
            })
            .collect(),
    ));
    let _ = write!(
        h,
        "<p><b>Sharp or concave obstacles.</b> Point landmarks grown into squares are convex and far apart; real obstacles form corridors and dead ends where online planning backtracks. The square inflation blocks {} cells where a disc of the same radius blocks {} (Q6): the square is safe for a round robot but closes gaps a disc would leave open.</p>",
        r.shapes.first().map_or(0, |x| x.obstacle_cells),
        r.shapes.get(1).map_or(0, |x| x.obstacle_cells)
    );
    let _ = write!(
        h,
        "<p><b>Turning in place and reversing.</b> The study's controller always drives forward (v ≥ v0 = {} m/s), so its tightest turn has a radius of v0/ω_max = {} m; a real differential-drive base can turn on the spot and reverse, as gridnav's pursuit controller does (below).</p>",
        g.v0,
        f(r.min_turn_radius_m, 3)
    );
    h.push_str(&terrain_section(study));
    h.push_str(&controller_section(study));
    h.push_str(&localisation_section(study));
    h.push_str("<p class=\"note\">Landmark positions: UTIAS Multi-Robot Cooperative Localization and Mapping Dataset, ds1 (Leung, Halpern, Barfoot and Liu, IJRR 2011). Made by gridnav.</p></body></html>\n");
    h
}

/// Q12's terrain: graded costs learned while driving.
fn terrain_section(study: &super::Study) -> String {
    let t = &study.terrain;
    let mut h = String::new();
    let time = |k: &str, r: u32| {
        t.rows
            .iter()
            .find(|x| x.knowledge == k && (r == 0 || x.sense_radius_cells == r))
            .and_then(|x| x.mean_time_s)
    };
    let _ = write!(
        h,
        "<p><b>Terrain with graded costs, learned while driving.</b> The unit model knows only free and occupied (1 or 1000). gridnav's costmap model gives every cell a cost on Nav2's scale (0 free, 1-252 graded, 253 inscribed, 254 lethal) and charges a move into a cell its length times 1 + {} × cost / 252; on terrain the robot moves at 1 − cost/254 of what it commands. Case {} from ({}, {}) to ({}, {}) on set B's grid must cross a band of {}, or go round it east; plan while driving with D* Lite, speed noise sd {} m/s and rad/s, {} seeds each. The planner knows the mud from the start, senses it like obstacles (sensing radius in cells), learns it only by driving over it, or never learns it:</p>",
        f(t.penalty, 1),
        esc(&t.case),
        t.start[0],
        t.start[1],
        t.goal[0],
        t.goal[1],
        esc(&t.terrain),
        t.noise,
        t.rows.first().map_or(0, |r| r.runs)
    );
    h.push_str(&table(
        &[
            "terrain",
            "sensing radius [cells]",
            "reached",
            "mean time [s]",
            "sd [s]",
            "mean distance [m]",
            "time on mud [s]",
        ],
        t.rows
            .iter()
            .map(|r| {
                vec![
                    r.knowledge.to_string(),
                    r.sense_radius_cells.to_string(),
                    format!("{}/{}", r.reached, r.runs),
                    r.mean_time_s.map_or("n/a".into(), |v| f(v, 1)),
                    r.sd_time_s.map_or("n/a".into(), |v| f(v, 2)),
                    r.mean_distance_m.map_or("n/a".into(), |v| f(v, 2)),
                    f(r.mean_time_on_terrain_s, 1),
                ]
            })
            .collect(),
    ));
    if let (Some(known), Some(blind)) = (time("known", 0), time("blind", 0)) {
        let _ = write!(
            h,
            "<p>Knowing the terrain buys {} s of {} ({} %): the planner goes round the mud, a longer way at full speed. Sensing it only one cell ahead, or learning it by driving onto it, buys next to nothing: by the time the robot knows it stands in the mud, going back costs more than going on. Sensing it 20 cells (2 m) ahead sees the band in time.</p>",
            f(blind - known, 1),
            f(blind, 1),
            f(100.0 * (blind - known) / blind, 0)
        );
    }
    h.push_str(&figure("q12", "the terrain case driven knowing the mud and blind to it"));
    h
}

fn batch_table(rows: &[super::robustness::BatchRow], label: &str) -> String {
    table(
        &[
            label,
            "case",
            "reached",
            "left the map",
            "mean time [s]",
            "mean time in inflated cells [s]",
            "mean time closer than safety radius [s]",
        ],
        rows.iter()
            .map(|r| {
                vec![
                    r.value.to_string(),
                    esc(&r.case),
                    format!("{}/{} ({:.0}%)", r.reached, r.runs, 100.0 * r.success_rate),
                    r.left_map.to_string(),
                    opt(r.mean_time_s, 1),
                    f(r.mean_time_in_occupied_s, 2),
                    f(r.mean_time_near_landmarks_s, 2),
                ]
            })
            .collect(),
    )
}

/// What the table says, in words, with its own numbers.
fn comparison_text(study: &Study) -> String {
    type Of = fn(&crate::eval::GroupSummary) -> Option<f64>;
    let mean = |grid: &str, f: Of| {
        let v: Vec<f64> =
            study.comparison.iter().filter(|r| r.grid == grid).filter_map(|r| f(&r.summary)).collect();
        if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
    };
    let t: Of = |s| s.time_s.map(|x| x.mean);
    let d: Of = |s| s.distance_m.map(|x| x.mean);
    let c: Of = |s| Some(s.clearance_p50_m);
    let n: Of = |s| s.time_near_obstacles_s.map(|x| x.mean);
    format!(
        "<p>Averaged over the three cases: the fine grid takes {} s against {} s on the coarse grid and drives {} m against {} m, \
because its waypoints are 0.1 m apart (the P-law's speed Kv·e_d + v0 stays near v0) and its unit-cost paths zigzag; \
its median smallest clearance is {} m against {} m, and it spends {} s closer than the safety radius against {} s. \
The coarse grid is faster and smoother but knows only which 1 m cell holds a landmark, so its paths pass corners close by.</p>",
        f(mean("fine", t), 1),
        f(mean("coarse", t), 1),
        f(mean("fine", d), 2),
        f(mean("coarse", d), 2),
        f(mean("fine", c), 3),
        f(mean("coarse", c), 3),
        f(mean("fine", n), 2),
        f(mean("coarse", n), 2)
    )
}

/// A rate with its 95 % Wilson interval.
fn rate(k: usize, n: usize, ci: [f64; 2]) -> String {
    format!("{k}/{n} [{:.0}–{:.0} %]", 100.0 * ci[0], 100.0 * ci[1])
}

/// Q12's localisation: steering by an estimate, against the sensor's noise; and the real log.
fn localisation_section(study: &Study) -> String {
    let l = &study.localisation;
    let mut h = String::new();
    if l.rows.is_empty() {
        return h;
    }
    let _ = write!(
        h,
        "<p><b>A robot that localises itself.</b> Steering by its estimate, not the truth: the controller and the planner read the pose the robot believes (<code>gridnav drive --localize</code>), while the true pose scores the run, which ends when the robot believes it stands in the goal cell (by twice its position's standard deviation, at most 0.35 of a cell) and has reached it only if it truly does. The estimators predict by the commanded speeds, which the speed noise makes wrong, and correct by a camera (landmarks {}–{} m away within {} rad of the heading, each seen at {} % of the steps, noise sd {} m and {} rad times the factor below): dead reckoning (odometry alone), an EKF with known correspondences (Probabilistic Robotics, Table 7.2) and a particle filter ({} particles; Table 8.2 with low-variance resampling). Set B ({}), planning while driving, speed noise sd {} m/s and rad/s, {} seeds per case and setting, pooled over the cases; intervals are 95 % Wilson; the error is each run's position RMSE over its steps (mean, and the 95th percentile over the runs); NEES is 3 on average for a consistent estimator (the median over the runs of each run's mean):</p>",
        l.sensor.range.0,
        l.sensor.range.1,
        l.sensor.field_of_view,
        100.0 * l.sensor.rate,
        l.sensor.sd_range,
        l.sensor.sd_bearing,
        l.particles,
        esc(&l.cases.join(", ")),
        l.noise,
        l.runs_per_group
    );
    let share = |k: usize, n: usize, ci: [f64; 2]| {
        format!("{}/{n} ({}–{} %)", k, f(100.0 * ci[0], 0), f(100.0 * ci[1], 0))
    };
    h.push_str(&table(
        &[
            "steering by",
            "sensor noise [x ds1]",
            "reached",
            "runs entering inflated or occupied cells",
            "believed arrived, had not",
            "position error RMSE [m] (p95)",
            "NEES (median of the runs' means)",
        ],
        l.rows
            .iter()
            .map(|r| {
                vec![
                    r.localize.title().to_string(),
                    if r.localize.sees_landmarks() { r.sensor_noise.to_string() } else { "–".into() },
                    share(r.reached, r.runs, r.success_ci),
                    share(r.collisions, r.runs, r.collision_ci),
                    r.mislocalised.to_string(),
                    r.rmse_m.map_or("–".into(), |e| format!("{} ({})", f(e.mean, 3), f(e.p95, 3))),
                    opt(r.median_nees, 2),
                ]
            })
            .collect(),
    ));
    h.push_str(&figure("q12-localisation", "one seed steered by the EKF and by dead reckoning"));
    match &l.log {
        Some(g) => {
            let _ = write!(
                h,
                "<p><b>The recorded log.</b> ds1's own odometry ({} rows over {} s) and camera ({} landmark sightings; {} of the other robots' barcodes skipped), from the start fitted to the sightings made before the robot first moves ({}, {}, {}): the EKF's normalised innovations lie inside their 95 % bound for {} % of the sightings; the particle filter ({} particles) stays {} m from the EKF on average ({} m at the 95th percentile, {} m at most); dead reckoning from the same start ends {} m from the EKF.</p>",
                g.odometry_rows,
                f(g.duration_s, 0),
                g.sightings,
                g.robot_sightings,
                f(g.start[0], 3),
                f(g.start[1], 3),
                f(g.start[2], 3),
                f(100.0 * g.nis_within_95, 1),
                g.particles,
                f(g.pf_from_ekf_m[0], 3),
                f(g.pf_from_ekf_m[1], 3),
                f(g.pf_from_ekf_m[2], 3),
                f(g.odometry_from_ekf_end_m, 2)
            );
            h.push_str(&figure("q12-ds1-log", "dead reckoning, the EKF and the particle filter over the ds1 log"));
        }
        None => h.push_str("<p><b>The recorded log.</b> ds1's odometry and sightings are not part of gridnav: give their folder as <code>gridnav report --ds1-log DIR</code> to run the estimators over them here, or see <code>gridnav localize</code>.</p>"),
    }
    h
}

/// Q12's controllers: the study's P-controller against regulated pure pursuit, same runs.
fn controller_section(study: &Study) -> String {
    let rows = &study.controllers;
    let mut h = String::new();
    let seeds = rows.first().map_or(0, |r| r.n);
    let _ = write!(
        h,
        "<p><b>A controller that keeps clear.</b> gridnav's <code>--controller pursuit</code> is regulated pure pursuit (Macenski et al., Autonomous Robots 2023): it steers on the arc through a point of the path 0.3–0.9 m ahead (shortened while the straight line to it crosses a cell not sensed free), along the plan thinned by line of sight with every step past an obstacle's corner taken by the cell beside it and the waypoints moved off the obstacles around them; it slows on tight arcs, near the goal and where it has not seen far enough to stop, turns in place above 45° of heading error and backs up to a point close behind. Each case on its own grid and set A on set B's grid, both modes, speed noise sd {} m/s and rad/s, {seeds} seeds per group, the same seeds for both controllers; intervals are 95 % (Wilson for rates, t for means):</p>",
        study.settings.drive_noise.v
    );
    h.push_str(&table(
        &[
            "case",
            "cell [m]",
            "mode",
            "controller",
            "reached",
            "runs entering inflated or occupied cells",
            "mean time in them [s]",
            "runs entering a landmark cell",
            "mean time to goal [s]",
            "clearance p5 [m]",
        ],
        rows.iter()
            .map(|r| {
                vec![
                    esc(&r.group.case),
                    r.group.cell_m.to_string(),
                    r.group.mode.name().to_string(),
                    r.group.controller.name().to_string(),
                    rate(r.reached, r.n, r.success_ci),
                    rate(r.collisions, r.n, r.collision_ci),
                    opt(r.time_in_occupied_s.map(|t| t.mean), 3),
                    rate(r.landmark_entries, r.n, r.landmark_entry_ci),
                    r.time_s
                        .map_or("–".into(), |t| format!("{:.1} [{:.1}, {:.1}]", t.mean, t.ci[0], t.ci[1])),
                    f(r.clearance_p5_m, 3),
                ]
            })
            .collect(),
    ));
    // Pair each pursuit group with the study group of the same coordinates.
    let pairs: Vec<(&crate::eval::GroupSummary, &crate::eval::GroupSummary)> = rows
        .iter()
        .filter(|r| r.group.controller == crate::eval::ControllerKind::Pursuit)
        .filter_map(|p| {
            rows.iter()
                .find(|s| {
                    s.group.controller == crate::eval::ControllerKind::Study
                        && s.group.case == p.group.case
                        && s.group.cell_m == p.group.cell_m
                        && s.group.mode == p.group.mode
                })
                .map(|s| (s, p))
        })
        .collect();
    let occ = |r: &crate::eval::GroupSummary| r.time_in_occupied_s.map_or(0.0, |t| t.mean);
    let time = |r: &crate::eval::GroupSummary| r.time_s.map_or(f64::INFINITY, |t| t.mean);
    let count = |mode: crate::sim::DriveMode,
                 better: &dyn Fn(f64, f64) -> bool,
                 of: &dyn Fn(&crate::eval::GroupSummary) -> f64| {
        let of_mode: Vec<_> = pairs.iter().filter(|(s, _)| s.group.mode == mode).collect();
        (of_mode.iter().filter(|(s, p)| better(of(p), of(s))).count(), of_mode.len())
    };
    let fifth = |p: f64, s: f64| p <= s / 5.0;
    let faster = |p: f64, s: f64| p < s;
    let (f5, fn_) = count(crate::sim::DriveMode::Follow, &fifth, &occ);
    let (p5, pn) = count(crate::sim::DriveMode::PlanWhileDriving, &fifth, &occ);
    let (ff, _) = count(crate::sim::DriveMode::Follow, &faster, &time);
    let (pf, _) = count(crate::sim::DriveMode::PlanWhileDriving, &faster, &time);
    let entries = |kind: crate::eval::ControllerKind| {
        rows.iter().filter(|r| r.group.controller == kind).map(|r| r.landmark_entries).sum::<usize>()
    };
    let (pl, sl) =
        (entries(crate::eval::ControllerKind::Pursuit), entries(crate::eval::ControllerKind::Study));
    let pn_all: usize = pairs.iter().map(|(_, p)| p.n).sum();
    let _ = write!(
        h,
        "<p>Pursuit entered a cell holding a landmark in {pl} of {pn_all} runs, the study's controller in {sl}. Following a path planned first, it spends at most a fifth of the study controller's time in inflated or occupied cells in {f5} of {fn_} groups and arrives sooner in {ff} of {fn_}: its path goes round corners by the cell beside them and keeps its waypoints off the obstacles, and a lookahead point on a thinned path lets it drive at up to 0.5 m/s instead of the P-law's near-v0 crawl between 0.1 m waypoints. Planning while driving, where the robot senses one cell around it, it does so in {p5} of {pn} groups and is faster in {pf} of {pn}: it must be able to stop 0.1 m short of any cell it has not seen, which on the 0.1 m grid holds it near 0.2 m/s. Runs that leave the map (B2 starts 5 cm from the edge) do so within the first second for both controllers: speed noise of 2 cm sd per step outruns any command the acceleration limit allows from rest.</p>"
    );
    h.push_str(&figure("q12-controllers", "one seed followed by the study's controller and by pursuit"));
    h
}

/// Links to a question's replay pages (`q5-A1.html`, ...), each named by what follows the prefix.
fn replay_links(study: &Study, question: &str) -> String {
    let prefix = format!("{question}-");
    let links: Vec<String> = study
        .replays
        .iter()
        .filter_map(|(name, _)| {
            let label = name.strip_prefix(&prefix)?.strip_suffix(".html")?;
            Some(format!(r#"<a href="{}">{}</a>"#, esc(name), esc(&label.replace('-', " "))))
        })
        .collect();
    if links.is_empty() {
        return String::new();
    }
    format!(
        "<p class=\"replays\">Replay, step by step in the browser (slider, arrow keys, zoom, hover a cell): {}</p>",
        links.join(" · ")
    )
}
