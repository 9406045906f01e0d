//! Every HTML page the commands write, as a reader's browser gets it:
//!
//! - well-formed (the pages are polyglot XHTML: they parse as XML) and self-contained (no
//!   fetched resource: no `src`/`href` to another host, no CSS `url()` or `@import`);
//! - rendered in headless Chromium at two window widths, with no element sticking out to the
//!   right of the window (except inside a scrolling box) and every figure drawn.
//!
//! The browser part needs Chromium (`chromium` on the PATH, Debian's package, or
//! `RIDEHEIGHT_CHROMIUM=/path/to/chrome`); without it, it is skipped with the reason printed.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The commands whose pages are checked, with the page each writes.
const PAGES: &[(&[&str], &str)] = &[
    (&["paper"], "report.html"),
    (
        &[
            "analyze",
            "--road",
            "iso:C",
            "--monte-carlo",
            "2",
            "--mc-duration",
            "2 s",
        ],
        "analyze.html",
    ),
    (
        &["analyze", "--car", "builtin:march-83c-active", "--road", "iso:C"],
        "analyze.html",
    ),
    (&["digital"], "digital.html"),
    (&["lqg", "--duration", "2 s"], "lqg.html"),
    (
        &["tradeoff", "--car", "builtin:march-83c-active", "--points", "12"],
        "tradeoff.html",
    ),
    (
        &["tradeoff", "--car", "builtin:march-83c-active-full", "--points", "12"],
        "tradeoff.html",
    ),
    (
        &["digital", "--car", "builtin:march-83c-full", "--points", "8"],
        "digital.html",
    ),
    (
        &["analyze", "--car", "builtin:march-83c-active-full", "--road", "iso:C"],
        "fullcar.html",
    ),
    (&["aero", "show"], "aero-show.html"),
    (&["aero", "trim", "--points", "12", "--hold", "rest"], "aero-trim.html"),
    (
        &[
            "aero",
            "stability",
            "--points",
            "20",
            "--controller",
            "lqg",
            "--schedule",
            "3",
        ],
        "aero-stability.html",
    ),
    (
        &[
            "aero",
            "porpoise",
            "--points",
            "6",
            "--dwell",
            "2 s",
            "--map-size",
            "4,3",
            "--ramp",
            "4 s",
        ],
        "aero-porpoise.html",
    ),
    (&["aero", "road"], "aero-road.html"),
    (&["aero", "lap"], "aero-lap.html"),
    (
        &[
            "aero",
            "stability",
            "--car",
            "builtin:ground-effect-full",
            "--points",
            "12",
        ],
        "aero-stability.html",
    ),
];

/// Writes every page into `root` and returns their paths.
fn write_pages(root: &Path) -> Vec<PathBuf> {
    PAGES
        .iter()
        .enumerate()
        .map(|(i, (args, page))| {
            let dir = root.join(format!("{i}-{}", args[0]));
            let out = Command::new(env!("CARGO_BIN_EXE_rideheight"))
                .args(*args)
                .arg("--out")
                .arg(&dir)
                .arg("--quiet")
                .output()
                .expect("the binary runs");
            assert!(
                out.status.success(),
                "rideheight {}: {}",
                args.join(" "),
                String::from_utf8_lossy(&out.stderr)
            );
            dir.join(page)
        })
        .collect()
}

/// What in `html` is not well-formed or would be fetched from elsewhere.
fn page_faults(html: &str) -> Vec<String> {
    let mut faults = Vec::new();
    let doc = match roxmltree::Document::parse_with_options(
        html,
        roxmltree::ParsingOptions {
            allow_dtd: true,
            ..Default::default()
        },
    ) {
        Ok(d) => d,
        Err(e) => return vec![format!("not well-formed: {e}")],
    };
    for n in doc.descendants().filter(|n| n.is_element()) {
        for a in n.attributes() {
            let v = a.value().trim();
            let fetched = matches!(a.name(), "src" | "href" | "srcset" | "data" | "poster" | "action");
            let external = v.starts_with("//") || v.contains("://") || v.starts_with("data:text/html");
            if fetched && external {
                faults.push(format!(
                    "<{} {}=\"{v}\"> points elsewhere",
                    n.tag_name().name(),
                    a.name()
                ));
            }
        }
        if matches!(n.tag_name().name(), "style" | "script")
            && let Some(t) = n.text()
            && (t.contains("url(") || t.contains("@import"))
        {
            faults.push(format!("<{}> fetches a resource", n.tag_name().name()));
        }
        if n.tag_name().name() == "link" || n.tag_name().name() == "iframe" {
            faults.push(format!("<{}> in a self-contained page", n.tag_name().name()));
        }
    }
    faults
}

#[test]
fn every_page_is_well_formed_and_self_contained() {
    let tmp = tempfile::tempdir().unwrap();
    for page in write_pages(tmp.path()) {
        let html = std::fs::read_to_string(&page).unwrap();
        let faults = page_faults(&html);
        assert!(faults.is_empty(), "{}: {}", page.display(), faults.join("; "));
    }
    // The check itself: a page with a fetched image, and one that is not well-formed, fail.
    assert!(!page_faults("<html><body><img src=\"https://example.com/a.png\"/></body></html>").is_empty());
    assert!(!page_faults("<html><body><p>open</body></html>").is_empty());
    assert!(!page_faults("<html><body><p>&nbsp;</p></body></html>").is_empty());
}

/// The browser's own check, run in the page: elements whose right edge lies beyond the window
/// (outside any scrolling box), a page wider than the window, figures without a drawn image.
const CHECK_JS: &str = r#"
(function () {
  var bad = [];
  var width = document.documentElement.clientWidth;
  function inScroller(e) {
    for (var p = e.parentElement; p; p = p.parentElement) {
      var o = getComputedStyle(p).overflowX;
      if (o === 'auto' || o === 'scroll' || o === 'hidden') return true;
    }
    return false;
  }
  var all = document.body.getElementsByTagName('*');
  for (var i = 0; i < all.length; i++) {
    var e = all[i];
    if (e.closest('svg') && e.tagName.toLowerCase() !== 'svg') continue;
    var r = e.getBoundingClientRect();
    if (r.width === 0 && r.height === 0) continue;
    if (r.right > width + 1 && !inScroller(e)) {
      bad.push('<' + e.tagName.toLowerCase() + '> reaches ' + Math.round(r.right) + ' px in a ' + width +
        ' px window: "' + (e.textContent || '').replace(/\s+/g, ' ').slice(0, 60) + '"');
    }
  }
  if (document.documentElement.scrollWidth > width + 1) {
    bad.push('the page scrolls sideways: ' + document.documentElement.scrollWidth + ' px in a ' + width + ' px window');
  }
  var figs = document.querySelectorAll('figure');
  for (var j = 0; j < figs.length; j++) {
    var s = figs[j].querySelector('svg, img');
    if (!s) { bad.push('figure ' + (j + 1) + ' has no image'); continue; }
    var b = s.getBoundingClientRect();
    if (b.width < 100 || b.height < 50) bad.push('figure ' + (j + 1) + ' is drawn ' + Math.round(b.width) + ' x ' + Math.round(b.height) + ' px');
    if (s.tagName.toLowerCase() === 'img' && !(s.complete && s.naturalWidth > 0)) bad.push('figure ' + (j + 1) + ' did not load');
    if (s.tagName.toLowerCase() === 'svg' && s.querySelectorAll('path, polyline, line, rect, circle, text').length < 10) bad.push('figure ' + (j + 1) + ' is nearly empty');
  }
  var out = document.createElement('pre');
  out.id = 'rideheight-check';
  out.textContent = '@@CHECK ' + figs.length + '\n' + bad.join('\n') + '\n@@END';
  document.body.appendChild(out);
})();
"#;

fn chromium() -> Result<PathBuf, String> {
    if let Some(p) = std::env::var_os("RIDEHEIGHT_CHROMIUM") {
        return Ok(PathBuf::from(p));
    }
    for name in ["chromium", "chromium-browser", "google-chrome", "chrome"] {
        if let Ok(out) = Command::new(name).arg("--version").output()
            && out.status.success()
        {
            return Ok(PathBuf::from(name));
        }
    }
    Err("no Chromium on the PATH (install Debian's `chromium` package, or set RIDEHEIGHT_CHROMIUM)".into())
}

/// Whether this Chromium can render a page and run the check here at all (a sandbox without
/// the shared memory or fonts it needs makes it exit without a page): a trivial page through
/// the same check; `Err` with Chromium's last line of stderr if not.
fn chromium_runs(chrome: &Path, dir: &Path) -> Result<(), String> {
    let probe = dir.join("smoke.html");
    std::fs::write(&probe, "<!DOCTYPE html><html><body><p>smoke</p></body></html>").unwrap();
    try_browser_check(chrome, &probe, 800).map(|_| ())
}

/// The page's figure count and the faults the browser found, at `width` px.
fn browser_check(chrome: &Path, page: &Path, width: u32) -> (usize, Vec<String>) {
    try_browser_check(chrome, page, width).unwrap_or_else(|why| panic!("{}: {why}", page.display()))
}

/// [`browser_check`], or why the browser did not run the check.
fn try_browser_check(chrome: &Path, page: &Path, width: u32) -> Result<(usize, Vec<String>), String> {
    let html = std::fs::read_to_string(page).unwrap();
    let probe = page.with_file_name("browser-check.html");
    let checked = html.replacen("</body>", &format!("<script>{CHECK_JS}</script></body>"), 1);
    std::fs::write(&probe, checked).unwrap();
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(chrome)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--window-size={width},900"))
        .args(["--virtual-time-budget=5000", "--dump-dom"])
        .arg(format!("file://{}", probe.canonicalize().unwrap().display()))
        .output()
        .expect("chromium runs");
    std::fs::remove_file(&probe).unwrap();
    let dom = String::from_utf8_lossy(&out.stdout);
    let (Some(a), Some(b)) = (dom.rfind("@@CHECK "), dom.rfind("@@END")) else {
        return Err(format!(
            "the browser did not run the check (exit {:?}): {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
        ));
    };
    let mut lines = dom[a + 8..b].lines();
    let figures = lines.next().unwrap_or("0").trim().parse().unwrap_or(0);
    let faults = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&quot;", "\"")
                .replace("&amp;", "&")
        })
        .collect();
    Ok((figures, faults))
}

#[test]
fn every_page_fits_the_window_and_draws_its_figures_in_chromium() {
    let chrome = match chromium() {
        Ok(c) => c,
        Err(why) => {
            eprintln!("skipped the browser test: {why}");
            return;
        }
    };
    let tmp = tempfile::tempdir().unwrap();
    if let Err(why) = chromium_runs(&chrome, tmp.path()) {
        eprintln!(
            "skipped the browser test: {} cannot render a page here: {why}",
            chrome.display()
        );
        return;
    }
    let pages = write_pages(tmp.path());
    let mut faults = Vec::new();
    for page in &pages {
        for width in [1280, 800] {
            let (figures, found) = browser_check(&chrome, page, width);
            // Each figure the command wrote (an SVG beside the page) is on the page.
            let svgs = std::fs::read_dir(page.parent().unwrap())
                .unwrap()
                .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "svg"))
                .count();
            assert_eq!(
                figures,
                svgs,
                "{}: figures on the page, SVG files beside it",
                page.display()
            );
            faults.extend(
                found
                    .into_iter()
                    .map(|f| format!("{} at {width} px: {f}", page.display())),
            );
        }
    }
    assert!(faults.is_empty(), "{}", faults.join("\n"));
    // The check itself: a page wider than the window, and a figure without a picture, fail.
    let wide = tmp.path().join("wide.html");
    std::fs::write(
        &wide,
        "<!DOCTYPE html><html><body><div style=\"width:3000px\">wide</div><figure><p>no picture</p></figure></body></html>",
    )
    .unwrap();
    let (_, found) = browser_check(&chrome, &wide, 1280);
    assert!(found.iter().any(|f| f.contains("reaches")), "{found:?}");
    assert!(found.iter().any(|f| f.contains("no image")), "{found:?}");
}
