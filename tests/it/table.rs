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
    let row = csv
        .lines()
        .find(|l| l.starts_with("south,b,arm,a,6,m,"))
        .expect(&csv);
    let f: Vec<&str> = row.split(',').collect();
    assert_eq!(
        (
            f[15],
            f[16].parse::<f64>().unwrap(),
            f[17].parse::<f64>().unwrap()
        ),
        ("wilcoxon", 0.03125, 0.125)
    );
    // m has no declared smallest effect: 1 % of the baseline's median; the interval is at
    // 1 − 0.05/4 (Bonferroni over the table's four tests).
    assert_eq!(f[14].parse::<f64>().unwrap(), 1.0 - 0.05 / 4.0);
    assert!(f[18].parse::<f64>().unwrap() > 0.0 && f[21].is_empty(), "{row}");
    let ev = csv
        .lines()
        .find(|l| l.starts_with("south,b,arm,a,6,runs with c > 0,"))
        .expect(&csv);
    assert!(ev.contains(",6,1,,,,mcnemar,0.03125,0.125,,,,"), "{ev}");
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
            "--metrics nope: no metric nope in runs.csv",
        ),
        (
            vec!["--by", "arm", "--metrics", "m>x"],
            "--metrics m>x: no metric x in runs.csv",
        ),
        (vec!["--by", "arm", "--metrics", "m>"], "NAME, or NAME>X"),
        (
            vec!["--by", "arm", "--by", "site", "--against", "a"],
            "give one --against per --by",
        ),
    ] {
        let mut a = vec!["table", d];
        a.extend(args);
        let o = shoal(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(says), "{a:?}: {says:?} in {err}");
    }
}

/// A formation that never settles is censored at the run's end, not left out: arm b never
/// settles in 4 of 8 paired runs (a 100 s run) and settles 1 s later in the rest, so every
/// one of the 8 differences is positive (exact signed-rank p = 2/256) and b's median rests on
/// a censored run; arm c settles within 0.2 s of a in every run, so it is equivalent within
/// the 1 s that settle times declare (TOST: every d − 1 negative and d + 1 positive, exact
/// p = 1/256), and so is arm d, 0.3 s later in every run (a difference that holds, p = 2/256,
/// but within 1 s); arm e is later by 0.2 to 1.8 s, a difference that holds but whose
/// equivalence within 1 s does not (TOST p = 57/256): no finding either way.
#[test]
fn never_settled_runs_are_censored_and_small_differences_are_equivalent() {
    let dir = tempdir("table-censored");
    let mut text = String::from("run_id,point_id,rep,seed,arm,status,error,duration_s,settle_time_s\n");
    let late = [0.2, 0.4, 1.5, 0.6, 0.3, 1.8, 0.5, 1.1];
    for (k, arm) in ["a", "b", "c", "d", "e"].iter().enumerate() {
        for (rep, late) in late.iter().enumerate() {
            let a = 40.0 + 3.0 * rep as f64;
            let v = match k {
                1 if rep % 2 == 0 => "nan".to_string(),
                1 => format!("{}", a + 1.0),
                2 => format!("{}", a + 0.2 - 0.05 * rep as f64),
                3 => format!("{}", a + 0.3 + 0.01 * rep as f64),
                4 => format!("{}", a + late),
                _ => format!("{a}"),
            };
            text += &format!("r{k}{rep},p{k},{rep},{rep},{arm},ok,,100,{v}\n");
        }
    }
    std::fs::write(dir.join("runs.csv"), text).unwrap();
    let d = dir.to_str().unwrap();
    let o = shoal(&["table", d, "--by", "arm", "--format", "csv"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = String::from_utf8(o.stdout).unwrap();
    let field = |arm: &str, i: usize| -> String {
        let l = csv
            .lines()
            .find(|l| l.starts_with(&format!("{arm},arm,a,8,")))
            .expect(&csv);
        l.split(',').nth(i).unwrap().to_string()
    };
    // arm, by, against, runs, metric, median, q1, q3, censored, with_event, difference,
    // ci_low, ci_high, ci_level, test, p, p_holm, delta, p_equivalence, p_equivalence_holm,
    // verdict.
    assert_eq!(field("b", 8), "4");
    assert_eq!(field("b", 15).parse::<f64>().unwrap(), 2.0 / 256.0);
    assert_eq!(field("b", 20), "higher");
    assert_eq!(field("b", 18), "");
    assert_eq!(field("c", 18).parse::<f64>().unwrap(), 1.0 / 256.0);
    assert_eq!(field("c", 20), "equivalent");
    assert_eq!(field("d", 15).parse::<f64>().unwrap(), 2.0 / 256.0);
    assert_eq!(field("d", 20), "equivalent");
    assert_eq!(field("e", 20), "");
    let o = shoal(&["table", d, "--by", "arm"]);
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(
        md.contains("(4 of 8 never)") && md.contains("| b | 8 | ≥ "),
        "{md}"
    );
    assert!(
        md.contains("settle_time_s: a run where it never came (4 of 40)"),
        "{md}"
    );
    assert!(
        md.contains("arm = c: settle_time_s within ±1.00 of arm = a"),
        "{md}"
    );
    assert!(
        md.contains("arm = e: settle_time_s differs from arm = a by 0.450, less than its smallest effect 1.00 (no finding"),
        "{md}"
    );
}
