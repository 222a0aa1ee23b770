//! Fewer points for drawing, with the same picture: a million rows become a few thousand
//! drawn points. Only the drawing is decimated; every statistic uses all rows (`stats`).

/// The x extent of one bucket: `buckets` of them across `range`.
fn bucket_of(x: f64, (lo, hi): (f64, f64), buckets: usize) -> usize {
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return 0;
    }
    (((x - lo) / span * buckets as f64).floor().max(0.0) as usize).min(buckets - 1)
}

/// A column being decimated: its bucket and its first, lowest, highest and last point as
/// (row index, point).
type Column = (usize, [(usize, (f64, f64)); 4]);

/// A line through `(x[i], y[i])` as drawn at `buckets` columns across `range`: per column the
/// first, lowest, highest and last point in row order (so steps and spikes survive). Rows with
/// a non-finite value are skipped; the line breaks where such rows span more than a column.
pub fn line(x: &[f64], y: &[f64], range: (f64, f64), buckets: usize) -> Vec<Vec<(f64, f64)>> {
    let buckets = buckets.max(1);
    let width = (range.1 - range.0) / buckets as f64;
    let mut segments: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    // The open column: (bucket, first, min, max, last) as (index, point).
    let mut open: Option<Column> = None;
    let mut last_valid_x = f64::NAN;
    let mut gap = false;
    let flush = |open: &mut Option<Column>, out: &mut Vec<(f64, f64)>| {
        if let Some((_, mut pts)) = open.take() {
            pts.sort_by_key(|p| p.0);
            let mut prev = usize::MAX;
            for (i, p) in pts {
                if i != prev {
                    out.push(p);
                    prev = i;
                }
            }
        }
    };
    for (i, (&xi, &yi)) in x.iter().zip(y).enumerate() {
        if !xi.is_finite() {
            continue;
        }
        if !yi.is_finite() {
            gap = true;
            continue;
        }
        if gap && (xi - last_valid_x).abs() > width {
            flush(&mut open, &mut current);
            if !current.is_empty() {
                segments.push(std::mem::take(&mut current));
            }
        }
        gap = false;
        last_valid_x = xi;
        let b = bucket_of(xi, range, buckets);
        let p = (i, (xi, yi));
        match &mut open {
            Some((ob, pts)) if *ob == b => {
                if yi < pts[1].1.1 {
                    pts[1] = p;
                }
                if yi > pts[2].1.1 {
                    pts[2] = p;
                }
                pts[3] = p;
            }
            _ => {
                flush(&mut open, &mut current);
                open = Some((b, [p; 4]));
            }
        }
    }
    flush(&mut open, &mut current);
    if !current.is_empty() {
        segments.push(current);
    }
    segments
}

/// The band between `lo[i]` and `hi[i]` at `buckets` columns: per column the lowest `lo` and
/// the highest `hi`, at the column's first and last x. One polygon outline per unbroken run.
pub fn band(
    x: &[f64],
    lo: &[f64],
    hi: &[f64],
    range: (f64, f64),
    buckets: usize,
) -> Vec<Vec<(f64, f64)>> {
    let buckets = buckets.max(1);
    let width = (range.1 - range.0) / buckets as f64;
    let mut runs: Vec<Vec<(f64, f64, f64, f64)>> = vec![Vec::new()];
    let mut last_valid_x = f64::NAN;
    let mut gap = false;
    let mut open: Option<(usize, f64, f64, f64, f64)> = None;
    for i in 0..x.len() {
        let (xi, l, h) = (x[i], lo[i], hi[i]);
        if !xi.is_finite() {
            continue;
        }
        if !l.is_finite() || !h.is_finite() {
            gap = true;
            continue;
        }
        let b = bucket_of(xi, range, buckets);
        let breaks = gap && (xi - last_valid_x).abs() > width;
        gap = false;
        last_valid_x = xi;
        match &mut open {
            Some((ob, _, x1, mn, mx)) if *ob == b && !breaks => {
                *x1 = xi;
                *mn = mn.min(l);
                *mx = mx.max(h);
            }
            _ => {
                if let Some((_, x0, x1, mn, mx)) = open.take()
                    && let Some(r) = runs.last_mut()
                {
                    r.push((x0, x1, mn, mx));
                }
                if breaks {
                    runs.push(Vec::new());
                }
                open = Some((b, xi, xi, l, h));
            }
        }
    }
    if let Some((_, x0, x1, mn, mx)) = open
        && let Some(r) = runs.last_mut()
    {
        r.push((x0, x1, mn, mx));
    }
    runs.into_iter()
        .filter(|r| !r.is_empty())
        .map(|r| {
            let mut outline: Vec<(f64, f64)> = Vec::with_capacity(4 * r.len());
            for &(x0, x1, _, mx) in &r {
                outline.push((x0, mx));
                if x1 != x0 {
                    outline.push((x1, mx));
                }
            }
            for &(x0, x1, mn, _) in r.iter().rev() {
                if x1 != x0 {
                    outline.push((x1, mn));
                }
                outline.push((x0, mn));
            }
            outline
        })
        .collect()
}

/// The points of a scatter that land on distinct cells of a `cells` x `cells` grid over the
/// ranges (a point on a cell already drawn adds nothing to the picture).
pub fn scatter(
    x: &[f64],
    y: &[f64],
    xr: (f64, f64),
    yr: (f64, f64),
    cells: usize,
) -> Vec<(f64, f64)> {
    let cells = cells.max(1);
    let mut seen = vec![false; cells * cells];
    let mut out = Vec::new();
    for (&xi, &yi) in x.iter().zip(y) {
        if !xi.is_finite() || !yi.is_finite() {
            continue;
        }
        let k = bucket_of(xi, xr, cells) * cells + bucket_of(yi, yr, cells);
        if !seen[k] {
            seen[k] = true;
            out.push((xi, yi));
        }
    }
    out
}

/// The rows of a path to draw: each at least `step` from the one kept before it (in the plane
/// of `a`, `b`), and always the first and last finite point.
pub fn path(a: &[f64], b: &[f64], step: f64) -> Vec<usize> {
    let mut kept: Vec<usize> = Vec::new();
    let mut last_finite = None;
    for (i, (&p, &q)) in a.iter().zip(b).enumerate() {
        if !p.is_finite() || !q.is_finite() {
            continue;
        }
        last_finite = Some(i);
        match kept.last() {
            Some(&k) if (p - a[k]).hypot(q - b[k]) < step => {}
            _ => kept.push(i),
        }
    }
    if let Some(l) = last_finite
        && kept.last() != Some(&l)
    {
        kept.push(l);
    }
    kept
}

/// One x per column where any row is flagged (for tick marks along an axis).
pub fn marks(
    x: &[f64],
    flagged: impl Fn(usize) -> bool,
    range: (f64, f64),
    buckets: usize,
) -> Vec<f64> {
    let buckets = buckets.max(1);
    let mut seen = vec![false; buckets];
    let mut out = Vec::new();
    for (i, &xi) in x.iter().enumerate() {
        if xi.is_finite() && flagged(i) {
            let b = bucket_of(xi, range, buckets);
            if !seen[b] {
                seen[b] = true;
                out.push(xi);
            }
        }
    }
    out
}
