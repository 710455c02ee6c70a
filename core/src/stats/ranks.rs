//! Average ranks with ties (SciPy's `rankdata(method="average")`), and the tie term.

/// The ranks (1-based, ties given their average) of `x`, and Σ (t³ − t) over the groups of
/// t tied values (the tie correction of the normal approximations).
pub fn average_ranks(x: &[f64]) -> (Vec<f64>, f64) {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut ranks = vec![0.0; x.len()];
    let mut ties = 0.0;
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && x[order[j]] == x[order[i]] {
            j += 1;
        }
        // Ranks i + 1 ..= j share their mean.
        let r = (i + 1 + j) as f64 / 2.0;
        order[i..j].iter().for_each(|&k| ranks[k] = r);
        let t = (j - i) as f64;
        ties += t * t * t - t;
        i = j;
    }
    (ranks, ties)
}

#[cfg(test)]
mod tests {
    /// scipy.stats.rankdata([3, 1, 4, 1, 5]) = [3, 1.5, 4, 1.5, 5]; one pair tied: 2³ − 2.
    #[test]
    fn ties_share_their_average_rank() {
        let (r, t) = super::average_ranks(&[3.0, 1.0, 4.0, 1.0, 5.0]);
        assert_eq!(r, vec![3.0, 1.5, 4.0, 1.5, 5.0]);
        assert_eq!(t, 6.0);
    }
}
