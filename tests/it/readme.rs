//! README blocks written from this code's output, so that none can go stale: each sits
//! between `<!-- begin:NAME ... -->` and `<!-- end:NAME -->` and is compared with what the
//! code prints now. After an intended change, `SHOAL_BLESS=1 cargo test readme` rewrites
//! them (say why in the commit). Blocks from slow runs are written by the scripts named in
//! their markers instead.

use crate::{repo, scenario};

/// Replaces the body of block `name` in `text` with `body`, keeping both markers.
pub fn with_block(text: &str, name: &str, body: &str) -> String {
    let begin = format!("<!-- begin:{name}");
    let end = format!("<!-- end:{name} -->");
    let a = text
        .find(&begin)
        .unwrap_or_else(|| panic!("README has no {begin}"));
    let a = a + text[a..].find("-->").expect("marker closes") + 3;
    let b = text.find(&end).unwrap_or_else(|| panic!("README has no {end}"));
    format!("{}\n{body}{}", &text[..a], &text[b..])
}

/// `shoal check` on the paper's formation: the spectra and the γ bounds.
fn check_block() -> String {
    let report = shoal::cli::check::report(&scenario("paper-formation.toml", &[]));
    let lines: Vec<&str> = report
        .lines()
        .filter(|l| {
            ["follower Laplacian", "lambda2 =", "H = L + B", "gamma ="]
                .iter()
                .any(|p| l.starts_with(p))
        })
        .collect();
    format!("```\n{}\n```\n", lines.join("\n"))
}

#[test]
fn readme_blocks_match_the_code() {
    let path = repo().join("README.md");
    let text = std::fs::read_to_string(&path).expect("README.md");
    let now = with_block(&text, "check", &check_block());
    if std::env::var_os("SHOAL_BLESS").is_some() {
        std::fs::write(&path, &now).expect("write README");
        return;
    }
    assert_eq!(
        now, text,
        "a README block is stale: `SHOAL_BLESS=1 cargo test readme` rewrites it"
    );
}
