//! Optimal one-to-one matching (the Hungarian / Kuhn-Munkres algorithm), as CLEAR MOT and the
//! identity measures need it.
//!
//! [`min_cost_matching`] takes a rectangular cost matrix whose forbidden pairs are `None` and
//! returns the matching with the most pairs and, among those, the smallest total cost. It is
//! the O(n^2 m) shortest-augmenting-path form with row and column potentials; forbidden pairs
//! get a cost larger than any sum of allowed ones, so they are used only where nothing else
//! fits, and dropped from the answer.

/// The matching of rows to columns with the most allowed pairs and then the least total cost;
/// `cost[row][col]` is `None` for a forbidden pair. Pairs come sorted by row. Every row must
/// have the same length.
pub fn min_cost_matching(cost: &[Vec<Option<f64>>]) -> Vec<(usize, usize)> {
    let rows = cost.len();
    let cols = cost.first().map_or(0, Vec::len);
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    let transpose = rows > cols;
    let (n, m) = if transpose {
        (cols, rows)
    } else {
        (rows, cols)
    };
    let entry = |i: usize, j: usize| {
        if transpose { cost[j][i] } else { cost[i][j] }
    };
    let allowed_sum: f64 = cost.iter().flatten().flatten().map(|c| c.abs()).sum();
    let forbidden = (allowed_sum + 1.0) * (n as f64 + 1.0);
    let dense: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..m).map(|j| entry(i, j).unwrap_or(forbidden)).collect())
        .collect();
    let assigned = hungarian(&dense);
    let mut pairs: Vec<(usize, usize)> = assigned
        .into_iter()
        .enumerate()
        .filter(|&(i, j)| entry(i, j).is_some())
        .map(|(i, j)| if transpose { (j, i) } else { (i, j) })
        .collect();
    pairs.sort_unstable();
    pairs
}

/// Minimum-cost assignment of every row of an `n x m` matrix (`n <= m`) to a distinct column:
/// `result[row] = column`.
fn hungarian(a: &[Vec<f64>]) -> Vec<usize> {
    let n = a.len();
    let m = a[0].len();
    // 1-based potentials and column owners, index 0 is the virtual start.
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; m + 1];
    let mut owner = vec![0usize; m + 1];
    let mut way = vec![0usize; m + 1];
    for i in 1..=n {
        owner[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let i0 = owner[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=m {
                if used[j] {
                    continue;
                }
                let reduced = a[i0 - 1][j - 1] - u[i0] - v[j];
                if reduced < min_to[j] {
                    min_to[j] = reduced;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[owner[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if owner[j0] == 0 {
                break;
            }
        }
        while j0 != 0 {
            let j1 = way[j0];
            owner[j0] = owner[j1];
            j0 = j1;
        }
    }
    let mut result = vec![0usize; n];
    for j in 1..=m {
        if owner[j] != 0 {
            result[owner[j] - 1] = j - 1;
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classic_square_case() {
        let c = |rows: &[[f64; 3]]| -> Vec<Vec<Option<f64>>> {
            rows.iter()
                .map(|r| r.iter().map(|v| Some(*v)).collect())
                .collect()
        };
        let cost = c(&[[4.0, 1.0, 3.0], [2.0, 0.0, 5.0], [3.0, 2.0, 2.0]]);
        assert_eq!(min_cost_matching(&cost), vec![(0, 1), (1, 0), (2, 2)]);
    }

    #[test]
    fn forbidden_pairs_are_dropped_and_cardinality_comes_first() {
        // Matching (0,0) alone is cheapest, but (0,1) + (1,0) matches two pairs.
        let cost = vec![vec![Some(0.0), Some(5.0)], vec![Some(5.0), None]];
        assert_eq!(min_cost_matching(&cost), vec![(0, 1), (1, 0)]);
        let none = vec![vec![None, None]];
        assert!(min_cost_matching(&none).is_empty());
        let tall = vec![vec![Some(3.0)], vec![Some(1.0)], vec![None]];
        assert_eq!(min_cost_matching(&tall), vec![(1, 0)]);
    }
}
