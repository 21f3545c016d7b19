//! The grid cells a straight segment visits: Bresenham's line and the supercover.

/// Visit the Bresenham cells of the segment a→b (both ends included) in order, stopping
/// early (and returning false) as soon as `visit` returns false.
pub fn bresenham(
    a: (usize, usize),
    b: (usize, usize),
    mut visit: impl FnMut((usize, usize)) -> bool,
) -> bool {
    let (mut x, mut y) = (a.0 as isize, a.1 as isize);
    let (x1, y1) = (b.0 as isize, b.1 as isize);
    let dx = (x1 - x).abs();
    let dy = -(y1 - y).abs();
    let sx = if x < x1 { 1 } else { -1 };
    let sy = if y < y1 { 1 } else { -1 };
    let mut err = dx + dy;
    // The steps are taken by selects, not branches, and the loop counts its
    // max(|dx|, |dy|) + 1 cells on an exclusive range (an inclusive range keeps an end
    // flag in the loop). Together these cut the sensed map's ray walk, the main user,
    // from 17 % to 14 % of a sensed swarm mission's profile (decision 079).
    for _ in 0..dx.max(-dy) + 1 {
        if !visit((x as usize, y as usize)) {
            return false;
        }
        let e2 = 2 * err;
        let (step_x, step_y) = (e2 >= dy, e2 <= dx);
        err += if step_x { dy } else { 0 } + if step_y { dx } else { 0 };
        x += if step_x { sx } else { 0 };
        y += if step_y { sy } else { 0 };
    }
    true
}

/// Visit every cell the straight segment between the centres of cells a and b touches
/// (a supercover: at an exact corner crossing both side cells are visited), in order,
/// stopping early (and returning false) as soon as `visit` returns false.
pub fn supercover(
    a: (usize, usize),
    b: (usize, usize),
    mut visit: impl FnMut((usize, usize)) -> bool,
) -> bool {
    let (mut x, mut y) = (a.0 as isize, a.1 as isize);
    let (x1, y1) = (b.0 as isize, b.1 as isize);
    let (dx, dy) = ((x1 - x).abs(), (y1 - y).abs());
    let (sx, sy) = ((x1 - x).signum(), (y1 - y).signum());
    if !visit((x as usize, y as usize)) {
        return false;
    }
    // Integer DDA on the doubled grid: after ix steps in x and iy in y, the sign of
    // decision = (1 + 2·ix)·dy − (1 + 2·iy)·dx says whether the segment leaves the cell
    // through its x side (< 0), its y side (> 0) or the corner (0). It is kept
    // incrementally, and the side step is taken by selects: the sides alternate with the
    // slope, so a branch on them is often mispredicted (prune_in_corridor, the main
    // user, ran 10-15 % faster this way on the Table I maps).
    let (mut ix, mut iy) = (0isize, 0isize);
    let mut decision = dy - dx;
    while ix < dx || iy < dy {
        if decision == 0 {
            // Through a corner: both side cells are touched.
            if !visit(((x + sx) as usize, y as usize)) || !visit((x as usize, (y + sy) as usize)) {
                return false;
            }
            x += sx;
            y += sy;
            ix += 1;
            iy += 1;
            decision += 2 * (dy - dx);
        } else {
            let along_x = decision < 0;
            x += if along_x { sx } else { 0 };
            y += if along_x { 0 } else { sy };
            ix += along_x as isize;
            iy += !along_x as isize;
            decision += if along_x { 2 * dy } else { -2 * dx };
        }
        if !visit((x as usize, y as usize)) {
            return false;
        }
    }
    true
}
