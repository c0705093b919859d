//! HTML building blocks of the report: escaping, number formatting, tables, figures.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use std::fmt::Write;

pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            _ => o.push(c),
        }
    }
    o
}

/// A number with 5 significant digits (plain notation in [1e-3, 1e6)).
pub fn num(v: f64) -> String {
    sig(v, 5)
}

/// A number with `digits` significant digits, trailing zeros dropped.
pub fn sig(v: f64, digits: i32) -> String {
    if !v.is_finite() {
        return "–".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (digits - 1 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let d = (digits - 1).max(0) as usize;
        format!("{v:.d$e}")
    }
}

pub fn opt(v: Option<f64>) -> String {
    v.map_or("–".into(), num)
}

/// An HTML table with a header row; cells are escaped.
pub fn table(header: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = String::from("<table>\n<tr>");
    for h in header {
        let _ = write!(s, "<th>{}</th>", escape(h));
    }
    s.push_str("</tr>\n");
    for r in rows {
        s.push_str("<tr>");
        for c in r {
            let _ = write!(s, "<td>{}</td>", escape(c));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    s
}

/// A figure with its PNG embedded as a data URI.
pub fn figure(id: &str, number: usize, caption: &str, png: &[u8], files: &[String]) -> String {
    format!(
        "<figure id=\"{id}\">\n<img alt=\"{alt}\" src=\"data:image/png;base64,{data}\">\n<figcaption>Figure {number}. {cap} <span class=\"files\">({files})</span></figcaption>\n</figure>\n",
        alt = escape(caption),
        data = STANDARD.encode(png),
        cap = escape(caption),
        files = escape(&files.join(", ")),
    )
}

pub const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}\
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}\
pre{background:#f7f7f7;border:1px solid #ddd;padding:.6em;overflow:auto;max-height:30em;font-size:.85em}\
figure{margin:1.2em 0}figure img{max-width:100%;border:1px solid #eee}figcaption{font-size:.9em;color:#444}\
.files{color:#888}.note{color:#a60}\
.warn{color:#8a3b00;background:#fff3e0;border-left:4px solid #e67e00;padding:.3em .6em}";
