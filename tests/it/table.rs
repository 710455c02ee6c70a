//! `shoal table` (issue 52): a sweep's runs.csv as a comparison table, in its three formats,
//! and the requests it refuses. Its p values against SciPy's: scripts/table-vs-scipy.py (CI).

use crate::{read, shoal, tempdir};

/// A paired sweep of two arms over two sites, 6 replications: arm b is arm a plus 1 at every
/// seed, so the signed-rank test is exact (6 pairs, no ties, no zeros): p = 2/64 at each site,
/// Holm over the table's two (and the events' two: b has the event in every run, a in none,
/// McNemar p = 2/64).
fn shifted_sweep(dir: &std::path::Path) {
    let mut text = String::from("run_id,point_id,rep,seed,site,arm,status,error,m,c\n");
    for (s, site) in ["north", "south"].iter().enumerate() {
        for (a, arm) in ["a", "b"].iter().enumerate() {
            for rep in 0..6 {
                let m = (rep * 7 % 5) as f64 + 0.25 * rep as f64 + a as f64;
                text += &format!(
                    "r{s}{a}{rep},p{s}{a},{rep},{},{site},{arm},ok,,{m},{a}\n",
                    100 * s + rep
                );
            }
        }
    }
    std::fs::write(dir.join("runs.csv"), text).unwrap();
}

#[test]
fn a_paired_sweep_becomes_a_table_in_markdown_csv_and_latex() {
    let dir = tempdir("table");
    shifted_sweep(&dir);
    let d = dir.to_str().unwrap();
    let o = shoal(&["table", d, "--by", "arm", "--metrics", "m,c>0"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(
        md.starts_with("| site | arm | runs | m (median [IQR]) | m: against arm = a |"),
        "{md}"
    );
    assert!(md.contains("| north | b | 6 |"), "{md}");
    assert!(
        md.contains("runs paired by seed: Wilcoxon signed-rank test"),
        "{md}"
    );
    // Four p values of 2/64 = 0.03125: Holm makes each 4 · 0.03125 = 0.125, no verdict.
    assert!(md.contains("Δ 1.00 [1.00, 1.00], p 0.031, Holm 0.125"), "{md}");
    assert!(!md.contains("\n- arm = b"), "{md}");
    let o = shoal(&["table", d, "--by", "arm", "--metrics", "m,c>0", "--format", "csv"]);
    let csv = String::from_utf8(o.stdout).unwrap();
    let row = csv.lines().find(|l| l.starts_with("south,b,6,m,")).expect(&csv);
    let f: Vec<&str> = row.split(',').collect();
    assert_eq!(
        (
            f[11],
            f[12].parse::<f64>().unwrap(),
            f[13].parse::<f64>().unwrap()
        ),
        ("wilcoxon", 0.03125, 0.125)
    );
    let ev = csv
        .lines()
        .find(|l| l.starts_with("south,b,6,runs with c > 0,"))
        .expect(&csv);
    assert!(ev.contains(",6,1,,,mcnemar,0.03125,0.125"), "{ev}");
    let out = dir.join("t.tex");
    let o = shoal(&[
        "table",
        d,
        "--by",
        "arm",
        "--format",
        "latex",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let tex = read(&out);
    assert!(
        tex.contains("\\toprule") && tex.contains("\\num{1.00}") && tex.contains("$\\Delta$"),
        "{tex}"
    );
}

/// Against a key that is not swept, a value the key never takes or a metric runs.csv does not
/// have: exit 2, saying what there is.
#[test]
fn requests_the_sweep_cannot_answer_are_refused() {
    let dir = tempdir("table-bad");
    shifted_sweep(&dir);
    let d = dir.to_str().unwrap();
    for (args, says) in [
        (
            vec!["--by", "seed"],
            "not a swept key (the sweep's are site, arm)",
        ),
        (
            vec!["--by", "arm", "--against", "c"],
            "--against c: arm takes a, b",
        ),
        (
            vec!["--by", "arm", "--metrics", "nope"],
            "--metrics nope: no such metric",
        ),
        (vec!["--by", "arm", "--metrics", "m>x"], "NAME or NAME>X"),
    ] {
        let mut a = vec!["table", d];
        a.extend(args);
        let o = shoal(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(says), "{a:?}: {says:?} in {err}");
    }
}
