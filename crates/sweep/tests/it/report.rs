//! `sweep report`: one self-contained HTML page of a study, whose timings survive a compaction;
//! an incomplete dataset's page says so (exit 1); a directory without a dataset is refused by
//! name and nothing is written. (CI also opens a page in headless Chromium:
//! scripts/check_report.py.)

use crate::common::*;

#[test]
fn a_report_shows_the_study_and_keeps_its_timings_through_a_compaction() {
    let t = tempfile::tempdir().unwrap();
    let spec = serde_json::json!({
        "name": "rep",
        "axes": {"theta0_deg": {"values": [0.0, 8.0, 12.0]}, "h_d": {"values": [0.003, 0.005]}},
        "span": {"seconds": 0.6}
    });
    let s = write_spec(t.path(), "rep", &spec);
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    // Two parts (one per shard), for the compaction below to merge.
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet", "--shard", "1/2"]);
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet", "--shard", "2/2"]);
    let r = ok(&["report", o]);
    assert!(r.contains("report written:"), "{r}");
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    for want in ["<!DOCTYPE html>", "id=\"fig-map\"", "id=\"fig-rate\"", "id=\"fig-wall\"", "complete and verified"] {
        assert!(page.contains(want), "the page lacks {want}");
    }
    assert!(page.contains("6 of the 6 stored runs have timings"), "timings");
    assert_eq!(page.matches("<rect x=").count(), 6 + 3 + 3, "six cells, three plot frames and their clips");
    assert!(!page.contains("<script") && !page.contains("src=") && !page.contains("href=\"http"), "self-contained");
    // Compaction carries every part's timings over.
    let c = ok(&["compact", o]);
    assert!(c.contains("2 part file(s) with 6 rows → 1 part file(s)"), "{c}");
    let to = t.path().join("again.html");
    ok(&["report", o, "-o", to.to_str().unwrap()]);
    let again = std::fs::read_to_string(&to).unwrap();
    assert!(again.contains("6 of the 6 stored runs have timings"), "timings after a compaction");
    // -o writes through a symbolic link, refuses a place inside the dataset, and `-`.
    let (target, link) = (t.path().join("target.html"), t.path().join("link.html"));
    std::fs::write(&target, "old").unwrap();
    std::os::unix::fs::symlink(&target, &link).unwrap();
    ok(&["report", o, "-o", link.to_str().unwrap()]);
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link is kept");
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("<!DOCTYPE html>"), "written through it");
    for inside in [out.join("runs/x.html"), out.join("runs.state/x.html")] {
        let r = sweep(&["report", o, "-o", inside.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
        assert!(stderr(&r).contains("inside the dataset's") && !inside.exists(), "{}", stderr(&r));
    }
    assert_eq!(status(&out).0, Some(0), "the dataset still verifies");
    let r = sweep(&["report", o, "-o", "-"]);
    assert!(r.status.code() == Some(2) && stderr(&r).contains("/dev/stdout"), "{}", stderr(&r));
}

#[test]
fn an_incomplete_dataset_is_said_and_a_missing_one_refused() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "inc", &short_spec("inc", 4));
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet", "--shard", "1/2"]);
    let r = sweep(&["report", o]);
    assert_eq!(r.status.code(), Some(1), "{}", stderr(&r));
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("not complete, or not verified"));
    let nothing = t.path().join("nothing");
    std::fs::create_dir(&nothing).unwrap();
    let r = sweep(&["report", nothing.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("nothing"), "{}", stderr(&r));
    assert_eq!(std::fs::read_dir(&nothing).unwrap().count(), 0, "nothing written");
}
