//! Planners: the proposed pipeline against A* and Theta* on the shipped worlds, and
//! property tests on random seeded maps.

use proptest::prelude::*;
use skyguide::experiments::table_i::{table_i_world, TABLE_I_MAPS};
use skyguide::map::DistanceField;
use skyguide::plan::{
    bresenham, gen_corridor, path_stats, supercover, FieldHeuristic, Method, PlanError, PlanOutput,
    Problem, SearchGrid,
};
use skyguide::world::World;
use std::path::Path;

fn plan_all(world: &World) -> (Problem, Vec<PlanOutput>) {
    let pb = Problem::from_world(world);
    let plans = Method::ALL
        .iter()
        .map(|m| {
            m.planner()
                .plan(&pb)
                .unwrap_or_else(|e| panic!("{}: {e}", m.name()))
        })
        .collect();
    (pb, plans)
}

fn get(plans: &[PlanOutput], m: Method) -> &PlanOutput {
    plans.iter().find(|p| p.method == m).unwrap()
}

/// The minimum clearance each method promises.
fn promised(pb: &Problem, m: Method) -> f64 {
    match m {
        Method::ThetaStar => pb.params.theta_inflation,
        _ => pb.params.d_min,
    }
}

/// Every Bresenham cell between consecutive waypoints, and every dense cell.
fn check_path(pb: &Problem, out: &PlanOutput) -> Result<(), String> {
    let need = promised(pb, out.method) as f32;
    let f: &DistanceField = &pb.f_o;
    let nx = pb.map.nx;
    let first = *out.cells.first().ok_or("empty path")?;
    let last = *out.cells.last().ok_or("empty path")?;
    if Some(pb.map.cell_at(first)) != pb.map.cell_of(pb.start)
        || Some(pb.map.cell_at(last)) != pb.map.cell_of(pb.goal)
    {
        return Err(format!(
            "{}: path does not join start and goal",
            out.method.name()
        ));
    }
    if out.waypoints.first() != Some(&pb.start) || out.waypoints.last() != Some(&pb.goal) {
        return Err(format!(
            "{}: waypoints do not start at start and end at goal",
            out.method.name()
        ));
    }
    for &c in &out.cells {
        if pb.map.occupied[c] || f.values[c] < need {
            return Err(format!(
                "{}: dense cell {:?} has F_o {} < {}",
                out.method.name(),
                pb.map.cell_at(c),
                f.values[c],
                need
            ));
        }
    }
    for w in out.waypoints.windows(2) {
        let (a, b) = (pb.map.cell_of(w[0]).unwrap(), pb.map.cell_of(w[1]).unwrap());
        let mut bad = None;
        bresenham(a, b, |c| {
            let i = c.1 * nx + c.0;
            if pb.map.occupied[i] || f.values[i] < need {
                bad = Some(c);
                return false;
            }
            true
        });
        if let Some(c) = bad {
            return Err(format!(
                "{}: segment {:?}->{:?} crosses {:?} with F_o {}",
                out.method.name(),
                a,
                b,
                c,
                f.values[c.1 * nx + c.0]
            ));
        }
    }
    // 8-connected dense path.
    for w in out.cells.windows(2) {
        let (a, b) = (pb.map.cell_at(w[0]), pb.map.cell_at(w[1]));
        if a.0.abs_diff(b.0) > 1 || a.1.abs_diff(b.1) > 1 {
            return Err(format!(
                "{}: dense path jumps {:?}->{:?}",
                out.method.name(),
                a,
                b
            ));
        }
    }
    if let Some(d) = &out.detail {
        if let Some(&c) = out.cells.iter().find(|&&c| !d.corridor.contains(c)) {
            return Err(format!(
                "W_fin cell {:?} is outside the corridor",
                pb.map.cell_at(c)
            ));
        }
        for w in d.w_opt.windows(2) {
            let mut ok = true;
            bresenham(pb.map.cell_at(w[0]), pb.map.cell_at(w[1]), |c| {
                ok &= d.corridor.contains(c.1 * nx + c.0);
                ok
            });
            if !ok {
                return Err("W_opt leaves the corridor".into());
            }
        }
    }
    Ok(())
}

fn compare_on(name: &str) {
    let w = World::load(name).unwrap();
    let (pb, plans) = plan_all(&w);
    for p in &plans {
        check_path(&pb, p).unwrap();
    }
    let st = |m| path_stats(&get(&plans, m).waypoints, &pb.f_o);
    let (pr, a, t) = (
        st(Method::Proposed),
        st(Method::AStar),
        st(Method::ThetaStar),
    );
    assert!(
        pr.length_m < a.length_m,
        "{name}: proposed {:.1} m not shorter than A* {:.1} m",
        pr.length_m,
        a.length_m
    );
    assert!(
        pr.min_clearance_m > t.min_clearance_m,
        "{name}: proposed clearance {:.2} not above Theta* {:.2}",
        pr.min_clearance_m,
        t.min_clearance_m
    );
    let d = get(&plans, Method::Proposed).detail.as_ref().unwrap();
    assert!(
        d.w_opt.len() < d.w_ini.len(),
        "{name}: reconnection removed waypoints"
    );
}

#[test]
fn forest_proposed_is_shorter_than_astar_and_safer_than_theta_star() {
    compare_on("forest.ron");
}

#[test]
fn paper_random_proposed_is_shorter_than_astar_and_safer_than_theta_star() {
    compare_on("paper_random.ron");
}

#[test]
fn narrow_gap_plans_through_the_gap() {
    let w = World::load("narrow_gap.ron").unwrap();
    let (pb, plans) = plan_all(&w);
    for p in &plans {
        check_path(&pb, p).unwrap();
    }
    let d = get(&plans, Method::Proposed).detail.as_ref().unwrap();
    let cells = &get(&plans, Method::Proposed).cells;
    let min_half_width = cells
        .iter()
        .map(|&c| d.corridor.f_u.values[c])
        .fold(f32::MAX, f32::min);
    let r_max = w.spec.formation.r_max;
    assert!(
        (min_half_width as f64) * w.spec.planner.c < r_max,
        "the gap is narrower than the full formation: half-width {min_half_width}"
    );
}

#[test]
fn unreachable_goal_is_a_typed_error_for_every_method() {
    let w = World::load("unreachable.ron").unwrap();
    let pb = Problem::from_world(&w);
    for m in Method::ALL {
        match m.planner().plan(&pb) {
            Err(PlanError::NoPath { .. }) => {}
            other => panic!(
                "{}: expected NoPath, got {:?}",
                m.name(),
                other.map(|p| p.waypoints.len())
            ),
        }
    }
}

#[test]
fn start_too_close_to_an_obstacle_is_a_typed_error() {
    let src = std::fs::read_to_string(super::world_path("forest.ron")).unwrap();
    let src = src.replace(
        "(x: 60.0, y: 70.0, radius: 1.5",
        "(x: 4.0, y: 50.0, radius: 1.5",
    );
    let w = World::from_str(&src, Path::new("close.ron")).unwrap();
    let pb = Problem::from_world(&w);
    assert!(matches!(
        Method::Proposed.planner().plan(&pb),
        Err(PlanError::TooClose { what: "start", .. })
    ));
}

/// A small random world as RON text.
pub(crate) fn random_world(seed: u64, count: usize, wall: bool) -> World {
    random_world_of(seed, count, wall, 80.0, 6)
}

/// A random 40 m high map of the given width (the goal 2 m from its east edge) with
/// `layers` corridor layers.
fn random_world_of(seed: u64, count: usize, wall: bool, width: f64, layers: usize) -> World {
    let boxes = if wall {
        "boxes: [(x: 40.0, y: 20.0, half_x: 1.0, half_y: 21.0)],"
    } else {
        ""
    };
    let src = format!(
        "World(name: \"prop\", map: (size: ({width:.1}, 40.0), cell: 1.0),
          obstacles: (random: Some((seed: {seed}, count: {count}, radius: (0.5, 2.5), keep_clear: 5.0)), {boxes}),
          mission: (start: (2.0, 20.0), goal: ({:.1}, 20.0), altitude: 5.0),
          planner: (k: 1.5, q: 2.5, r_f: 8.0, d_min: 2.0, explored_ratio: 0.5, window: 3, corridor_layers: {layers},
                    theta_inflation: 2.0, v_max: 3.5, a_max: 1.0, j_max: 0.8, s_max: 0.8, c: 0.9),
          formation: (followers: 5, r_max: 4.0))",
        width - 2.0
    );
    World::from_str(&src, Path::new("prop.ron")).unwrap()
}

/// W_fin as searched on the corridor's compact layout is the A* on the whole map
/// restricted to R_s (where F_u is above W_fin's floor) with F_u (same path, cell for
/// cell).
fn w_fin_matches_full_grid_search(pb: &Problem, out: &PlanOutput) -> Result<(), String> {
    let d = out.detail.as_ref().ok_or("no detail")?;
    let c = &d.corridor;
    let (&s, &g) = (
        d.w_fin_raw.first().ok_or("empty")?,
        d.w_fin_raw.last().ok_or("empty")?,
    );
    // R_s where F_u leaves room for the formation (W_fin's floor).
    let floor = pb.w_fin_floor() as f32;
    let passable: Vec<bool> = c
        .mask
        .iter()
        .zip(&c.f_u.values)
        .map(|(&m, &f)| m && f >= floor)
        .collect();
    let grid = SearchGrid {
        nx: pb.map.nx,
        ny: pb.map.ny,
        cell: pb.map.cell,
        passable: &passable,
    };
    let h = FieldHeuristic {
        field: &c.f_u.values,
        k: pb.params.k,
        q: pb.params.q,
        r_f: c.f_u.clamp as f64,
    };
    let full = grid
        .astar(s, g, h)
        .ok_or("full-grid search found no path")?;
    if full.path != d.w_fin_raw {
        return Err(format!(
            "paths differ: {} cells on the compact layout, {} on the map",
            d.w_fin_raw.len(),
            full.path.len()
        ));
    }
    Ok(())
}

/// `check` holds for the proposed plan on every shipped world that has one.
fn holds_on_shipped_worlds(check: fn(&Problem, &PlanOutput) -> Result<(), String>) {
    for name in ["forest.ron", "paper_random.ron", "narrow_gap.ron"] {
        let pb = Problem::from_world(&World::load(name).unwrap());
        let out = Method::Proposed.planner().plan(&pb).unwrap();
        assert_eq!(check(&pb, &out), Ok(()), "{name}");
    }
}

#[test]
fn w_fin_on_the_compact_corridor_is_the_full_grid_search() {
    holds_on_shipped_worlds(w_fin_matches_full_grid_search);
}

proptest! {
    #![proptest_config(crate::seeded_cases(48))]
    #[test]
    fn random_maps_w_fin_is_the_full_grid_search(seed in 0u64..1_000_000, count in 5usize..60) {
        let pb = Problem::from_world(&random_world(seed, count, false));
        if let Ok(out) = Method::Proposed.planner().plan(&pb) {
            let same = w_fin_matches_full_grid_search(&pb, &out);
            prop_assert!(same.is_ok(), "{:?}", same);
        }
    }

    #[test]
    fn random_maps_give_safe_paths_or_no_path(seed in 0u64..1_000_000, count in 5usize..60) {
        let w = random_world(seed, count, false);
        let pb = Problem::from_world(&w);
        for m in Method::ALL {
            match m.planner().plan(&pb) {
                Ok(out) => prop_assert!(check_path(&pb, &out).is_ok(), "{:?}", check_path(&pb, &out)),
                Err(PlanError::NoPath { .. }) => {}
                // The proposed method keeps room for the smallest formation: where none is
                // left, it says where (and plain A* at d_min may still pass there).
                Err(PlanError::TooNarrow { room, needed, .. }) if m == Method::Proposed => {
                    prop_assert!(room < needed, "too narrow with room {room} >= {needed}");
                }
                Err(PlanError::TooClose { clearance, needed, .. }) if m == Method::Proposed => {
                    prop_assert!(clearance < needed);
                    prop_assert!((needed - pb.route_clearance_tight()).abs() < 1e-9
                        || (needed - pb.route_clearance()).abs() < 1e-9);
                }
                Err(e) => prop_assert!(false, "{}: unexpected {e}", m.name()),
            }
        }
    }

    #[test]
    fn walled_random_maps_have_no_path(seed in 0u64..1_000_000, count in 0usize..30) {
        let w = random_world(seed, count, true);
        let pb = Problem::from_world(&w);
        for m in Method::ALL {
            let r = m.planner().plan(&pb);
            let no_path = matches!(r, Err(PlanError::NoPath { .. }))
                || (m == Method::Proposed && matches!(r, Err(PlanError::TooClose { .. })));
            prop_assert!(no_path, "{}: {:?} through the wall", m.name(), r.map(|o| o.waypoints));
        }
    }
}

/// The exact distance of every cell to the corridor's boundary cells (and to every cell
/// outside R_s), clamped as F_u is.
fn boundary_distance_of(pb: &Problem, c: &skyguide::plan::Corridor) -> DistanceField {
    let mut seed: Vec<bool> = c.mask.iter().map(|&m| !m).collect();
    for &b in &c.boundary {
        seed[b] = true;
    }
    DistanceField::from_seeds(pb.map.nx, pb.map.ny, pb.map.cell, c.f_u.clamp as f64, &seed)
}

#[test]
fn corridor_f_u_is_the_exact_distance_to_the_boundary() {
    for name in ["forest.ron", "narrow_gap.ron"] {
        let w = World::load(name).unwrap();
        let pb = Problem::from_world(&w);
        let out = Method::Proposed.planner().plan(&pb).unwrap();
        let c = &out.detail.as_ref().unwrap().corridor;
        let exact = boundary_distance_of(&pb, c);
        for (i, (&a, &b)) in c.f_u.values.iter().zip(&exact.values).enumerate() {
            assert!(
                (a - b).abs() < 1e-4,
                "{name}: F_u at {:?}: {a} vs exact {b}",
                pb.map.cell_at(i)
            );
        }
        // The corridor is the eq. (6) layer set: every cell keeps F_o >= d_min.
        assert!(c
            .mask
            .iter()
            .zip(&pb.f_o.values)
            .all(|(&m, &f)| !m || f as f64 >= pb.params.d_min));
        assert!(c
            .layer_map()
            .iter()
            .all(|&l| l == u16::MAX || (l as usize) <= pb.params.corridor_layers));
    }
}

/// genCorridor against a plain queue BFS of eq. (6): the same layer for every cell, the
/// same mask and the same boundary (corridor cells with an in-map 8-neighbour outside),
/// and F_u the exact distance transform of what bounds it.
fn corridor_is_the_layer_set(pb: &Problem, out: &PlanOutput) -> Result<(), String> {
    let d = out.detail.as_ref().ok_or("no detail")?;
    let (nx, ny) = (pb.map.nx, pb.map.ny);
    let c = gen_corridor(
        &d.w_opt,
        &pb.f_o,
        pb.params.d_min,
        pb.params.corridor_layers,
    );
    let mut layer = vec![u16::MAX; nx * ny];
    let mut queue = std::collections::VecDeque::new();
    for w in d.w_opt.windows(2) {
        bresenham((w[0] % nx, w[0] / nx), (w[1] % nx, w[1] / nx), |(x, y)| {
            if layer[y * nx + x] == u16::MAX {
                layer[y * nx + x] = 0;
                queue.push_back(y * nx + x);
            }
            true
        });
    }
    while let Some(i) = queue.pop_front() {
        let k = layer[i];
        if k as usize == pb.params.corridor_layers {
            continue;
        }
        let (x, y) = ((i % nx) as isize, (i / nx) as isize);
        for (dx, dy) in (-1..=1).flat_map(|a| (-1..=1).map(move |b| (a, b))) {
            let (cx, cy) = (x + dx, y + dy);
            if cx < 0 || cy < 0 || cx >= nx as isize || cy >= ny as isize {
                continue;
            }
            let j = cy as usize * nx + cx as usize;
            if layer[j] == u16::MAX && pb.f_o.values[j] as f64 >= pb.params.d_min {
                layer[j] = k + 1;
                queue.push_back(j);
            }
        }
    }
    let c_layer = c.layer_map();
    if c_layer != layer {
        let i = (0..nx * ny).find(|&i| c_layer[i] != layer[i]).unwrap_or(0);
        return Err(format!(
            "layer of cell {:?}: {} vs {} by the plain BFS",
            (i % nx, i / nx),
            c_layer[i],
            layer[i]
        ));
    }
    let inside = |x: isize, y: isize| {
        x < 0
            || y < 0
            || x >= nx as isize
            || y >= ny as isize
            || layer[y as usize * nx + x as usize] != u16::MAX
    };
    let boundary: Vec<usize> = (0..nx * ny)
        .filter(|&i| {
            let (x, y) = ((i % nx) as isize, (i / nx) as isize);
            inside(x, y)
                && layer[i] != u16::MAX
                && (-1..=1).any(|a| (-1..=1).any(|b| !inside(x + a, y + b)))
        })
        .collect();
    let mask: Vec<bool> = layer.iter().map(|&l| l != u16::MAX).collect();
    if c.mask != mask || c.cells != mask.iter().filter(|&&m| m).count() {
        return Err("mask or cell count differ".into());
    }
    if c.boundary != boundary {
        return Err(format!(
            "boundary: {} cells vs {} by the plain BFS",
            c.boundary.len(),
            boundary.len()
        ));
    }
    // F_u: the exact distance to the nearest cell outside R_s or on its boundary.
    let mut seed: Vec<bool> = mask.iter().map(|&m| !m).collect();
    for &b in &boundary {
        seed[b] = true;
    }
    let exact = DistanceField::from_seeds(nx, ny, pb.map.cell, c.f_u.clamp as f64, &seed);
    for (i, (&a, &b)) in c.f_u.values.iter().zip(&exact.values).enumerate() {
        if (a - b).abs() > 1e-4 {
            return Err(format!("F_u at {:?}: {a} vs exact {b}", (i % nx, i / nx)));
        }
    }
    Ok(())
}

#[test]
fn corridor_is_the_eq_6_layer_set() {
    holds_on_shipped_worlds(corridor_is_the_layer_set);
}

/// A row whose corridor cells come in two stretches more than a bitset word (64 cells)
/// apart is passed to F_u's passes as two runs: Table I's map 2 has such rows (its path
/// doubles back across them), and its corridor is still the layer set with exact F_u.
#[test]
fn corridor_with_far_apart_stretches_in_a_row_is_the_eq_6_layer_set() {
    let pb = Problem::from_world(&table_i_world(400.0, 200.0, 2).unwrap());
    let out = Method::Proposed.planner().plan(&pb).unwrap();
    let c = &out.detail.as_ref().unwrap().corridor;
    let nx = pb.map.nx;
    let widest_gap = (0..pb.map.ny)
        .map(|y| {
            let cols: Vec<usize> = (0..nx).filter(|&x| c.mask[y * nx + x]).collect();
            cols.windows(2).map(|w| w[1] - w[0] - 1).max().unwrap_or(0)
        })
        .max()
        .unwrap_or(0);
    assert!(
        widest_gap > 64,
        "widest gap in a corridor row: {widest_gap} cells"
    );
    corridor_is_the_layer_set(&pb, &out).unwrap();
}

proptest! {
    #![proptest_config(crate::seeded_cases(48))]
    #[test]
    fn random_maps_corridor_is_the_eq_6_layer_set(
        seed in 0u64..1_000_000,
        count in 5usize..60,
        // Widths around one and two 64-cell bitset words.
        width in prop::sample::select(vec![63.0, 64.0, 65.0, 80.0, 127.0, 128.0, 129.0]),
        // F_u's row pass works by windows up to 64 layers and by the envelope beyond.
        layers in prop::sample::select(vec![6usize, 6, 6, 70]),
    ) {
        let pb = Problem::from_world(&random_world_of(seed, count, false, width, layers));
        if let Ok(out) = Method::Proposed.planner().plan(&pb) {
            let same = corridor_is_the_layer_set(&pb, &out);
            prop_assert!(same.is_ok(), "{:?}", same);
        }
    }
}

#[test]
fn table_i_takes_five_different_maps_per_size_and_map_0_is_paper_random() {
    let occupied = |w: &World| Problem::from_world(w).map.occupied;
    let maps: Vec<Vec<bool>> = (0..TABLE_I_MAPS)
        .map(|m| occupied(&table_i_world(400.0, 200.0, m).unwrap()))
        .collect();
    assert_eq!(maps.len(), 5);
    assert!(
        maps[0] == occupied(&World::load("paper_random.ron").unwrap()),
        "map 0 of 400x200 is not paper_random.ron"
    );
    for i in 0..maps.len() {
        for j in i + 1..maps.len() {
            assert!(
                maps[i] != maps[j],
                "maps {i} and {j} have the same obstacles"
            );
        }
    }
}

/// Whether the segment between the centres of cells a and b meets the closed square of
/// cell c, exactly: on the doubled grid (centres at odd coordinates, cell c spanning
/// [2c, 2c + 2]) by clipping the parameter t ∈ [0, 1] against the four sides, the bounds
/// kept as fractions compared by cross-multiplication.
fn segment_touches(a: (i64, i64), b: (i64, i64), c: (i64, i64)) -> bool {
    let (p0, d) = (
        [2 * a.0 + 1, 2 * a.1 + 1],
        [2 * (b.0 - a.0), 2 * (b.1 - a.1)],
    );
    let (lo, hi) = ([2 * c.0, 2 * c.1], [2 * c.0 + 2, 2 * c.1 + 2]);
    // t_enter = num/den ≤ t_exit, starting from [0, 1].
    let (mut enter, mut exit) = ((0i64, 1i64), (1i64, 1i64));
    for k in 0..2 {
        if d[k] == 0 {
            if p0[k] < lo[k] || p0[k] > hi[k] {
                return false;
            }
            continue;
        }
        // Where the line crosses lo and hi along axis k, as fractions with den > 0.
        let mut ts = [(lo[k] - p0[k], d[k]), (hi[k] - p0[k], d[k])];
        for t in &mut ts {
            if t.1 < 0 {
                *t = (-t.0, -t.1);
            }
        }
        let less = |x: (i64, i64), y: (i64, i64)| x.0 * y.1 < y.0 * x.1;
        let (t_in, t_out) = if less(ts[1], ts[0]) {
            (ts[1], ts[0])
        } else {
            (ts[0], ts[1])
        };
        if less(enter, t_in) {
            enter = t_in;
        }
        if less(t_out, exit) {
            exit = t_out;
        }
    }
    enter.0 * exit.1 <= exit.0 * enter.1
}

/// The textbook all-octant Bresenham loop (branch on each axis), the reference the
/// branch-free [`bresenham`] must follow cell for cell.
fn bresenham_textbook(a: (usize, usize), b: (usize, usize)) -> Vec<(usize, usize)> {
    let (mut x, mut y) = (a.0 as isize, a.1 as isize);
    let (x1, y1) = (b.0 as isize, b.1 as isize);
    let (dx, dy) = ((x1 - x).abs(), -(y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    let mut err = dx + dy;
    let mut cells = vec![(x as usize, y as usize)];
    while (x, y) != (x1, y1) {
        let e2 = 2 * err;
        if e2 >= dy {
            err += dy;
            x += sx;
        }
        if e2 <= dx {
            err += dx;
            y += sy;
        }
        cells.push((x as usize, y as usize));
    }
    cells
}

#[test]
fn bresenham_visits_the_textbook_cells_and_stops_when_told() {
    let n = 14usize;
    for a in (0..n * n).map(|i| (i % n, i / n)) {
        for b in (0..n * n).map(|i| (i % n, i / n)) {
            let want = bresenham_textbook(a, b);
            let mut got = Vec::new();
            assert!(bresenham(a, b, |c| {
                got.push(c);
                true
            }));
            assert_eq!(got, want, "{a:?} -> {b:?}");
            // Told to stop at the k-th cell, it visits the first k and says so.
            let k = want.len().div_ceil(2);
            let mut seen = 0;
            assert!(!bresenham(a, b, |_| {
                seen += 1;
                seen < k
            }));
            assert_eq!(seen, k, "{a:?} -> {b:?}");
        }
    }
}

proptest! {
    #![proptest_config(crate::seeded_cases(256))]
    /// The supercover visits exactly the cells whose closed square the segment between
    /// the two cell centres meets (corner crossings included), each once, each step to an
    /// 8-neighbour, from a to b.
    #[test]
    fn supercover_is_every_cell_the_segment_touches(
        ax in 0usize..24, ay in 0usize..24, bx in 0usize..24, by in 0usize..24
    ) {
        let mut cells = Vec::new();
        let finished = supercover((ax, ay), (bx, by), |c| {
            cells.push(c);
            true
        });
        prop_assert!(finished);
        prop_assert_eq!(cells.first().copied(), Some((ax, ay)));
        prop_assert_eq!(cells.last().copied(), Some((bx, by)));
        for w in cells.windows(2) {
            let step = (w[0].0.abs_diff(w[1].0), w[0].1.abs_diff(w[1].1));
            prop_assert!(step.0 <= 1 && step.1 <= 1 && step != (0, 0), "step {:?}", w);
        }
        let mut seen = cells.clone();
        seen.sort_unstable();
        seen.dedup();
        prop_assert_eq!(seen.len(), cells.len(), "a cell visited twice");
        let (a, b) = ((ax as i64, ay as i64), (bx as i64, by as i64));
        for x in ax.min(bx)..=ax.max(bx) {
            for y in ay.min(by)..=ay.max(by) {
                let touched = segment_touches(a, b, (x as i64, y as i64));
                prop_assert_eq!(
                    seen.binary_search(&(x, y)).is_ok(),
                    touched,
                    "cell ({}, {}) on ({}, {}) -> ({}, {})", x, y, ax, ay, bx, by
                );
            }
        }
    }
}

/// forest_unknown.ron's forest redrawn with 330 trunks (seed 780), with the map known.
fn forest_330_known() -> World {
    let src = std::fs::read_to_string(super::world_path("forest_unknown.ron"))
        .unwrap()
        .replace("seed: 42,", "seed: 780,")
        .replace("count: 260,", "count: 330,");
    let mut w = World::from_str(&src, Path::new("forest_330.ron")).unwrap();
    w.spec.sensing = None;
    World::from_spec(w.spec, Path::new("forest_330.ron"), &src).unwrap()
}

#[test]
fn a_route_the_smallest_formation_fits_is_not_refused_for_the_grids_margins() {
    // Its widest route leaves 3.00 m beyond d_min for a formation 1.42 m wide, but the
    // corridor's F_u, measured to boundary cells up to √2 cells inside the d_min contour,
    // read 1.41 m there: W_fin found no room in the first corridor and the second
    // attempt's clearance (width + 2.1 cells) refused it, though the sensed mission on
    // the same forest flew it to the goal.
    let w = forest_330_known();
    let pb = Problem::from_world(&w);
    let out = Method::Proposed.planner().plan(&pb).expect("a route");
    assert_eq!(check_path(&pb, &out), Ok(()));
    let c = &out.detail.as_ref().unwrap().corridor;
    // F_u is the distance to the boundary cells raised to the clearance beyond d_min
    // (a formation of radius c·F_u about the cell keeps d_min), and none outside R_s.
    let cells = boundary_distance_of(&pb, c);
    let mut raised = 0;
    for (i, (&u, &o)) in c.f_u.values.iter().zip(&pb.f_o.values).enumerate() {
        if !c.mask[i] {
            assert_eq!(u, 0.0);
            continue;
        }
        let (b, room) = (cells.values[i], o - pb.params.d_min as f32);
        assert!(u >= b - 1e-4, "F_u {u} below the boundary distance {b}");
        assert!(
            u <= b.max(room) + 1e-4,
            "F_u {u} at {:?} beyond both {b} and F_o - d_min {room}",
            pb.map.cell_at(i)
        );
        raised += usize::from(u > b + 1e-4);
    }
    assert!(raised > 0, "the corridor's room was counted exactly");
    let r = super::sim::fly_world(&w, "rgc", 1);
    assert!(r.reached_goal && r.collisions == 0, "{:?}", r.failure);
}
