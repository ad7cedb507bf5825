//! The HTML document: `assets/report.html` with the vendored uPlot, the report's own script
//! and styles, and the data inlined.

use serde_json::Value;

/// The vendored uPlot (see `vendor/uplot-1.6.32/README.md`).
pub(crate) const UPLOT_VERSION: &str = "1.6.32";
const UPLOT_JS: &str = include_str!("../vendor/uplot-1.6.32/uPlot.iife.min.js");
const UPLOT_CSS: &str = include_str!("../vendor/uplot-1.6.32/uPlot.min.css");
const UPLOT_LICENSE: &str = include_str!("../vendor/uplot-1.6.32/LICENSE");
/// uPlot's banner comment names its repository; a report names no external URL.
const UPLOT_BANNER_URL: &str = "https://github.com/leeoniya/uPlot";

const TEMPLATE: &str = include_str!("../assets/report.html");
const REPORT_JS: &str = include_str!("../assets/report.js");
const REPORT_CSS: &str = include_str!("../assets/report.css");

/// Text safe inside a `<script>` or `<style>` element: no `</` that could close it early
/// (`<\/` means the same in JavaScript strings, JSON strings and regular expressions).
fn inert(text: &str) -> String {
    text.replace("</", "<\\/")
}

/// Text safe inside an HTML comment.
fn comment(text: &str) -> String {
    text.replace("--", "- -")
}

/// The whole document for the page's data `data`.
pub(crate) fn document(data: &Value) -> String {
    let title = data["title"].as_str().unwrap_or("flpec report");
    let title = title
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    // In JSON a `<` can only stand inside a string, where `\u003c` means the same: the
    // data cannot close its element or open a comment.
    let json = data.to_string().replace('<', "\\u003c");
    TEMPLATE
        .replace("@TITLE@", &title)
        .replace(
            "@UPLOT_LICENSE@",
            &comment(&format!("uPlot {UPLOT_VERSION}\n{UPLOT_LICENSE}")),
        )
        .replace("/*@UPLOT_CSS@*/", UPLOT_CSS)
        .replace("/*@REPORT_CSS@*/", REPORT_CSS)
        .replace(
            "/*@UPLOT_JS@*/",
            &inert(&UPLOT_JS.replace(UPLOT_BANNER_URL, "uPlot")),
        )
        .replace("/*@REPORT_JS@*/", &inert(REPORT_JS))
        .replace("@DATA@", &json)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_document_names_no_external_url_and_cannot_be_closed_by_its_data() {
        let html =
            document(&json!({"kind": "run", "title": "a<b", "runs": [{"x": "</script><b>"}]}));
        for scheme in ["http://", "https://", "//cdn", "src=\"http"] {
            assert!(!html.contains(scheme), "{scheme} found in the report");
        }
        assert_eq!(
            html.matches("</script>").count(),
            3,
            "uPlot, data, report script"
        );
        assert!(html.contains("<title>flpec report: a&lt;b</title>"));
        assert!(!html.contains("@DATA@") && !html.contains("/*@"));
    }
}
