//! Communication graphs (ARCHITECTURE.md §6): the designed graph of a scenario, its Laplacian
//! spectrum and gain bounds, the switching policies that decide a_kl(t), and the measures of
//! the effective graph (edges, components, λ2).
//!
//! Agent 0 is the leader; agents 1..N are the followers. Graph files (`topologies/`) name
//! edges among followers and the followers that are pinned to (hear) the leader.

use nalgebra::{Complex, DMatrix};
use petgraph::unionfind::UnionFind;
use serde::Serialize;

/// The designed interaction graph over all agents (leader = 0).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// Number of agents, leader included.
    pub agents: usize,
    /// Undirected follower–follower edges (k, l), 1 ≤ k < l < agents, sorted.
    pub edges: Vec<(usize, usize)>,
    /// Every follower pair is an edge (`edges` is then left empty, so large swarms cost
    /// nothing here).
    pub all_to_all: bool,
    /// Followers that hear the leader: the leader → k edges, b_k = 1 in H = L + B.
    pub pinned: Vec<usize>,
}

/// Families of graphs a topology file can ask for instead of listing edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Generator {
    Ring,
    Star,
    Line,
    Complete,
}

impl Generator {
    /// Follower edges over followers 1..=n (a star is centred on follower 1).
    pub fn edges(self, n: usize) -> Vec<(usize, usize)> {
        let mut e = Vec::new();
        match self {
            Generator::Line => e.extend((1..n).map(|k| (k, k + 1))),
            Generator::Ring => {
                e.extend((1..n).map(|k| (k, k + 1)));
                if n >= 3 {
                    e.push((1, n));
                }
            }
            Generator::Star => e.extend((2..=n).map(|k| (1, k))),
            Generator::Complete => {
                for k in 1..=n {
                    e.extend((k + 1..=n).map(|l| (k, l)));
                }
            }
        }
        e
    }
}

impl Design {
    pub fn followers(&self) -> usize {
        self.agents - 1
    }

    /// Whether the design lets follower k use agent l's data.
    pub fn designed(&self, k: usize, l: usize) -> bool {
        if k == 0 {
            return false; // the leader anchors the formation and listens to no one
        }
        if l == 0 {
            return self.pinned.contains(&k);
        }
        self.all_to_all || self.edges.binary_search(&(k.min(l), k.max(l))).is_ok()
    }

    /// The follower edges, listed even for an all-to-all design.
    pub fn edge_list(&self) -> Vec<(usize, usize)> {
        if self.all_to_all {
            Generator::Complete.edges(self.followers())
        } else {
            self.edges.clone()
        }
    }

    /// Laplacian of the follower graph alone (the paper's L, nodes 1..N as rows 0..N−1).
    pub fn follower_laplacian(&self) -> DMatrix<f64> {
        let edges: Vec<(usize, usize)> = self.edge_list().iter().map(|&(k, l)| (k - 1, l - 1)).collect();
        laplacian(self.followers(), &edges)
    }

    /// H = L + B with B = diag(b_k), b_k = 1 for pinned followers (paper Lemma 6).
    pub fn pinned_laplacian(&self) -> DMatrix<f64> {
        pinned_laplacian(self.agents, |k, l| self.designed(k, l))
    }
}

/// H = L + B over followers 1..n−1 of a graph that may be directed: `uses(k, l)` says
/// follower k uses agent l's data (a_kl = 1; l = 0 the leader, b_k). Row k−1 sums k's
/// neighbours, so H is not symmetric when a link runs one way only.
pub fn pinned_laplacian(agents: usize, uses: impl Fn(usize, usize) -> bool) -> DMatrix<f64> {
    let n = agents.saturating_sub(1);
    let mut h = DMatrix::zeros(n, n);
    for k in 1..agents {
        for l in (0..agents).filter(|&l| l != k && uses(k, l)) {
            h[(k - 1, k - 1)] += 1.0;
            if l > 0 {
                h[(k - 1, l - 1)] -= 1.0;
            }
        }
    }
    h
}

/// Laplacian L = Δ − A of an undirected graph (paper Eq. 7).
pub fn laplacian(n: usize, edges: &[(usize, usize)]) -> DMatrix<f64> {
    let mut l = DMatrix::zeros(n, n);
    for &(a, b) in edges {
        if a == b {
            continue;
        }
        l[(a, b)] -= 1.0;
        l[(b, a)] -= 1.0;
        l[(a, a)] += 1.0;
        l[(b, b)] += 1.0;
    }
    l
}

/// Eigenvalues of a symmetric matrix, ascending.
pub fn spectrum(m: &DMatrix<f64>) -> Vec<f64> {
    if m.nrows() == 0 {
        return Vec::new();
    }
    // Eigenvalues only: no eigenvectors are accumulated.
    let mut ev: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    ev
}

/// Algebraic connectivity: the second-smallest Laplacian eigenvalue (0 when disconnected).
///
/// Householder tridiagonalisation, then bisection on Sturm sequence counts for that one
/// eigenvalue (Golub & Van Loan, *Matrix Computations*, 4th ed., §8.4.1), instead of the
/// whole spectrum: samples of large swarms call this often.
pub fn lambda2(n: usize, edges: &[(usize, usize)]) -> f64 {
    if n < 2 {
        return 0.0;
    }
    let t = nalgebra::linalg::SymmetricTridiagonal::new(laplacian(n, edges));
    let (a, b) = (t.diagonal(), t.off_diagonal());
    // Gershgorin bounds of the tridiagonal matrix.
    let radius =
        |i: usize| (if i > 0 { b[i - 1].abs() } else { 0.0 }) + (if i + 1 < n { b[i].abs() } else { 0.0 });
    let mut lo = (0..n).map(|i| a[i] - radius(i)).fold(f64::INFINITY, f64::min);
    let mut hi = (0..n).map(|i| a[i] + radius(i)).fold(f64::NEG_INFINITY, f64::max);
    // Eigenvalues below x: the negative terms of the Sturm sequence of T − xI.
    let floor = f64::EPSILON * (hi - lo).abs().max(1.0);
    let below = |x: f64| {
        let mut count = 0;
        let mut q = 1.0;
        for i in 0..n {
            let off = if i > 0 { b[i - 1] * b[i - 1] } else { 0.0 };
            q = a[i] - x - if i > 0 { off / q } else { 0.0 };
            if q == 0.0 {
                q = -floor;
            }
            count += (q < 0.0) as usize;
        }
        count
    };
    let tolerance = 4.0 * f64::EPSILON * hi.abs().max(lo.abs()).max(1.0);
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if below(mid) >= 2 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    // Round-off can leave −1e−16 for a disconnected graph; λ2 is non-negative by theory.
    (0.5 * (lo + hi)).max(0.0)
}

/// Number of connected components of an undirected graph.
pub fn components(n: usize, edges: &[(usize, usize)]) -> usize {
    let mut uf = UnionFind::<usize>::new(n);
    for &(a, b) in edges {
        uf.union(a, b);
    }
    let mut roots: Vec<usize> = (0..n).map(|i| uf.find(i)).collect();
    roots.sort_unstable();
    roots.dedup();
    roots.len()
}

/// Eigenvalues of a square matrix, complex in general (a directed graph's Laplacian is not
/// symmetric); sorted by real part, then imaginary. A symmetric matrix goes to the symmetric
/// solver (real eigenvalues, robust to repeated ones); any other to the real Schur form,
/// which may not converge on a hard matrix: `None` then, rather than a hang.
pub fn complex_spectrum(m: &DMatrix<f64>) -> Option<Vec<Complex<f64>>> {
    let mut v: Vec<Complex<f64>> = if m == &m.transpose() {
        spectrum(m).into_iter().map(|x| Complex::new(x, 0.0)).collect()
    } else {
        let schur = nalgebra::Schur::try_new(m.clone(), 1e-12, 100 * m.nrows().max(10))?;
        schur.complex_eigenvalues().iter().copied().collect()
    };
    v.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Some(v)
}

/// Theorem 1 (second-order consensus, ẍ = −M x − γ M ẋ, ARCHITECTURE.md §4) with the
/// necessary and sufficient condition of Yu, Chen & Cao (2010, Automatica 46(6):1089–1095,
/// Theorem 1): apart from `zeros` eigenvalues at 0 (one for a Laplacian L with a spanning
/// tree, none for a pinned H = L + B whose followers all reach the leader), every eigenvalue
/// μ of M has Re μ > 0, and γ² > max Im²μ / (Re μ·|μ|²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GammaBounds {
    /// The γ that must be exceeded: 0 for a real spectrum, where any γ > 0 converges; `None`
    /// when no γ does (another zero eigenvalue, or one with Re μ ≤ 0).
    pub exact: Option<f64>,
    /// Whether every eigenvalue is real (an undirected graph's are).
    pub real: bool,
    /// The paper's sufficient bound, max sqrt(2/Re μ): enough, not needed.
    pub paper: f64,
}

pub fn gamma_bounds(eigs: &[Complex<f64>], zeros: usize) -> GammaBounds {
    const TOL: f64 = 1e-9;
    let nonzero: Vec<&Complex<f64>> = eigs.iter().filter(|m| m.norm() > TOL).collect();
    let real = eigs.iter().all(|m| m.im.abs() <= TOL);
    let paper = nonzero
        .iter()
        .map(|m| (2.0 / m.re).sqrt())
        .fold(0.0_f64, f64::max);
    let reaches = eigs.len() - nonzero.len() == zeros && nonzero.iter().all(|m| m.re > TOL);
    let exact = reaches.then(|| {
        nonzero
            .iter()
            .map(|m| (m.im * m.im / (m.re * m.norm_sqr())).sqrt())
            .fold(0.0_f64, f64::max)
    });
    GammaBounds { exact, real, paper }
}

/// Lemma 5 (Eq. 19–23): for a symmetric Laplacian with D distinct nonzero eigenvalues
/// λ_2..λ_{D+1}, the step sizes α_i = 1/λ_{i+1} give ∏_i (I − α_i L) = (1/N) 11ᵀ: average
/// consensus in exactly D steps. Eigenvalues closer than `tol` count as one.
pub fn finite_time_steps(l: &DMatrix<f64>, tol: f64) -> Vec<f64> {
    let mut distinct: Vec<f64> = Vec::new();
    for ev in spectrum(l).into_iter().filter(|e| *e > tol) {
        if distinct.last().is_none_or(|d| (ev - d).abs() > tol) {
            distinct.push(ev);
        }
    }
    distinct.into_iter().map(|e| 1.0 / e).collect()
}

/// The largest entry of |∏_i (I − α_i L) − (1/N) 11ᵀ| for the given step sizes.
pub fn finite_time_residual(l: &DMatrix<f64>, steps: &[f64]) -> f64 {
    let n = l.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let prod = steps.iter().fold(id.clone(), |acc, a| (&id - l * *a) * acc);
    let avg = DMatrix::from_element(n, n, 1.0 / n as f64);
    (prod - avg).amax()
}

pub mod policy;
pub use policy::{Candidate, Policy, SwitchingPolicy, Uses};

#[cfg(test)]
mod tests {
    use super::*;

    /// ARCHITECTURE.md §6: the paper's house graph, followers 1..5 (0–1, 1–2, 2–3, 3–4, 4–0, 0–3).
    fn house() -> Design {
        Design {
            agents: 6,
            edges: vec![(1, 2), (1, 4), (1, 5), (2, 3), (3, 4), (4, 5)],
            all_to_all: false,
            pinned: vec![1],
        }
    }

    #[test]
    fn house_graph_spectrum_is_exact() {
        // ARCHITECTURE.md §6 and paper §5: {0, (5−√5)/2, (7−√5)/2, (5+√5)/2, (7+√5)/2}.
        let s5 = 5f64.sqrt();
        let want = [
            0.0,
            (5.0 - s5) / 2.0,
            (7.0 - s5) / 2.0,
            (5.0 + s5) / 2.0,
            (7.0 + s5) / 2.0,
        ];
        let got = spectrum(&house().follower_laplacian());
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?}");
        }
        assert!((want[1] - 1.382).abs() < 5e-4);
    }

    #[test]
    fn lambda2_of_house_and_of_a_disconnected_graph() {
        let h = house();
        let e: Vec<_> = h.edges.iter().map(|&(a, b)| (a - 1, b - 1)).collect();
        assert!((lambda2(5, &e) - 1.381966).abs() < 1e-6);
        assert!(lambda2(4, &[(0, 1), (2, 3)]) < 1e-12);
        // The complete graph K_n has λ2 = n; the path P_n has 2 − 2cos(π/n).
        let k6: Vec<(usize, usize)> = (0..6).flat_map(|a| (a + 1..6).map(move |b| (a, b))).collect();
        assert!((lambda2(6, &k6) - 6.0).abs() < 1e-12);
        let p7: Vec<(usize, usize)> = (0..6).map(|a| (a, a + 1)).collect();
        let exact = 2.0 - 2.0 * (std::f64::consts::PI / 7.0).cos();
        assert!((lambda2(7, &p7) - exact).abs() < 1e-12);
        assert_eq!(components(4, &[(0, 1), (2, 3)]), 2);
        assert_eq!(components(5, &e), 1);
    }

    #[test]
    fn lambda2_by_bisection_matches_the_full_spectrum() {
        // Pseudo-random graphs of every density: the second entry of the QR spectrum.
        let mut z = 12345u64;
        for n in [2usize, 3, 10, 40, 90] {
            for density in [0.05, 0.3, 0.9] {
                let mut edges = Vec::new();
                for a in 0..n {
                    for b in a + 1..n {
                        z = z
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        if ((z >> 11) as f64 / (1u64 << 53) as f64) < density {
                            edges.push((a, b));
                        }
                    }
                }
                let full = spectrum(&laplacian(n, &edges))[1].max(0.0);
                let fast = lambda2(n, &edges);
                assert!(
                    (full - fast).abs() < 1e-9 * full.max(1.0),
                    "n {n}, p {density}: {full} vs {fast}"
                );
            }
        }
    }

    #[test]
    fn paper_gamma_bound_is_sqrt_2_over_lambda2() {
        let b = gamma_bounds(&complex_spectrum(&house().follower_laplacian()).unwrap(), 1);
        assert!((b.paper - (2.0 / 1.381966f64).sqrt()).abs() < 1e-6);
        assert_eq!((b.exact, b.real), (Some(0.0), true));
        // Pinned, H has no zero eigenvalue; counted as a Laplacian's, it would have one too few.
        let h = complex_spectrum(&house().pinned_laplacian()).unwrap();
        assert_eq!(gamma_bounds(&h, 0).exact, Some(0.0));
        assert_eq!(gamma_bounds(&h, 1).exact, None);
    }

    /// A directed 3-cycle (1 → 2 → 3 → 1): L's eigenvalues are 0 and 3/2 ± i√3/2, so Yu, Chen
    /// & Cao's condition reads γ² > (3/4) / ((3/2)·3) = 1/6.
    #[test]
    fn theorem_1_on_a_directed_cycle_needs_gamma_above_one_over_root_6() {
        let mut l = DMatrix::<f64>::identity(3, 3);
        for k in 0..3 {
            l[(k, (k + 1) % 3)] = -1.0;
        }
        let eigs = complex_spectrum(&l).unwrap();
        assert!((eigs[2].im - 3f64.sqrt() / 2.0).abs() < 1e-12 && (eigs[2].re - 1.5).abs() < 1e-12);
        let b = gamma_bounds(&eigs, 1);
        assert!(!b.real);
        assert!((b.exact.unwrap() - (1.0f64 / 6.0).sqrt()).abs() < 1e-12, "{b:?}");
        // Two followers that hear no one: H has zero eigenvalues; no γ converges.
        let lost = pinned_laplacian(3, |_, _| false);
        assert_eq!(gamma_bounds(&complex_spectrum(&lost).unwrap(), 0).exact, None);
    }

    #[test]
    fn a_one_way_link_makes_the_pinned_laplacian_asymmetric() {
        // Follower 1 hears the leader; follower 2 hears 1, not the other way.
        let h = pinned_laplacian(3, |k, l| (k, l) == (1, 0) || (k, l) == (2, 1));
        assert_eq!(h, DMatrix::from_row_slice(2, 2, &[1.0, 0.0, -1.0, 1.0]));
    }

    #[test]
    fn lemma5_product_is_the_averaging_matrix() {
        // The house graph has 4 distinct nonzero eigenvalues; a path of 6 has 5.
        let l = house().follower_laplacian();
        let steps = finite_time_steps(&l, 1e-9);
        assert_eq!(steps.len(), 4);
        assert!(finite_time_residual(&l, &steps) < 1e-9);
        let path = laplacian(6, &[(0, 1), (1, 2), (2, 3), (3, 4), (4, 5)]);
        let steps = finite_time_steps(&path, 1e-9);
        assert_eq!(steps.len(), 5);
        assert!(finite_time_residual(&path, &steps) < 1e-9);
        // Leaving a step out breaks it.
        assert!(finite_time_residual(&path, &steps[1..]) > 1e-3);
    }

    #[test]
    fn generators_build_the_named_graphs() {
        assert_eq!(Generator::Ring.edges(4), vec![(1, 2), (2, 3), (3, 4), (1, 4)]);
        assert_eq!(Generator::Star.edges(3), vec![(1, 2), (1, 3)]);
        assert_eq!(Generator::Line.edges(3), vec![(1, 2), (2, 3)]);
        assert_eq!(Generator::Complete.edges(4).len(), 6);
    }
}
