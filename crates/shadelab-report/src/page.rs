//! The report page as data (sections of paragraphs, image rows, tables, plots) and its two
//! renderings: a self-contained `index.html` (inline CSS, relative links to files in the same
//! folder, no server, no network) and `report.md` with the same content. Invariant: both
//! renderings are pure functions of the [`Document`] (no clock, no paths outside the folder),
//! and every image or link they emit is a relative path the [`Document`] names.

use std::fmt::Write as _;

/// One image in a row of images.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Path of the image relative to the report folder (forward slashes).
    pub src: String,
    /// Caption under the image.
    pub caption: String,
    /// Optional companion file to link (an SVG of a plot, an EXR of a render).
    pub link: Option<(String, String)>,
}

impl Figure {
    /// An image with a caption.
    pub fn new(src: impl Into<String>, caption: impl Into<String>) -> Self {
        Self {
            src: src.into(),
            caption: caption.into(),
            link: None,
        }
    }

    /// The same figure with a link to a companion file (`label`, relative path).
    pub fn with_link(mut self, label: impl Into<String>, href: impl Into<String>) -> Self {
        self.link = Some((label.into(), href.into()));
        self
    }
}

/// A table with a header row.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows of cells (as many as the header).
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with these column names and no rows.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Self {
            header: header.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) -> &mut Self {
        self.rows.push(cells.into_iter().map(Into::into).collect());
        self
    }
}

/// A piece of a section.
#[derive(Clone, Debug, PartialEq)]
pub enum Block {
    /// A paragraph of plain text (escaped; `backticks` become code).
    Para(String),
    /// A sub-heading.
    Heading(String),
    /// A row of images shown side by side.
    Figures(Vec<Figure>),
    /// A table.
    Table(Table),
    /// A bulleted list.
    List(Vec<String>),
    /// A highlighted note (warnings, caveats).
    Note(String),
}

/// A section of the report, with an anchor.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// Anchor id (letters, digits and '-').
    pub id: String,
    /// Heading.
    pub title: String,
    /// Content.
    pub blocks: Vec<Block>,
}

impl Section {
    /// An empty section.
    pub fn new(id: impl Into<String>, title: impl Into<String>) -> Self {
        Self {
            id: id.into(),
            title: title.into(),
            blocks: Vec::new(),
        }
    }

    /// Append a paragraph.
    pub fn para(&mut self, text: impl Into<String>) -> &mut Self {
        self.blocks.push(Block::Para(text.into()));
        self
    }

    /// Append a block.
    pub fn push(&mut self, b: Block) -> &mut Self {
        self.blocks.push(b);
        self
    }

    /// Every relative file path the section refers to (images and links).
    pub fn files(&self) -> Vec<String> {
        let mut out = Vec::new();
        for b in &self.blocks {
            if let Block::Figures(figs) = b {
                for f in figs {
                    out.push(f.src.clone());
                    if let Some((_, href)) = &f.link {
                        out.push(href.clone());
                    }
                }
            }
        }
        out
    }
}

/// The whole report.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Document {
    /// Page title.
    pub title: String,
    /// Paragraphs before the table of contents.
    pub intro: Vec<Block>,
    /// Sections in order.
    pub sections: Vec<Section>,
    /// Files listed at the end (metrics.json, report.md...), as (label, relative path).
    pub downloads: Vec<(String, String)>,
}

/// Escape text for HTML.
pub fn escape_html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// How the prose cites the project's statement of the model.
pub const MODEL_CITATION: &str = "docs/model.md";

/// The report's own copy of that document, written beside the page so that every citation
/// resolves wherever the report folder is moved.
pub const MODEL_FILE: &str = "model.md";

/// Escape HTML, turn `code` spans into `<code>` elements and citations of the model into links
/// to the report's copy of it.
fn inline_html(s: &str) -> String {
    let mut out = String::new();
    for (i, part) in s.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{}</code>", escape_html(part));
        } else {
            let link = format!("<a href=\"{MODEL_FILE}\">{MODEL_CITATION}</a>");
            out.push_str(&escape_html(part).replace(MODEL_CITATION, &link));
        }
    }
    out
}

/// Markdown text with citations of the model linked to the report's copy of it.
fn inline_md(s: &str) -> String {
    let link = format!("[{MODEL_CITATION}]({MODEL_FILE})");
    let parts: Vec<String> = s
        .split('`')
        .enumerate()
        .map(|(i, part)| {
            if i % 2 == 1 {
                part.to_owned()
            } else {
                part.replace(MODEL_CITATION, &link)
            }
        })
        .collect();
    parts.join("`")
}

/// Escape characters Markdown would read as table separators or markup in a cell.
fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// Percent-encode the characters of a relative path that are not safe in a URL.
pub fn url_path(p: &str) -> String {
    let mut out = String::new();
    for b in p.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'/' | b'~' => {
                out.push(b as char)
            }
            _ => {
                let _ = write!(out, "%{b:02X}");
            }
        }
    }
    out
}

const CSS: &str = "
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:0 auto;padding:1.5em;color:#222;line-height:1.45}
h1{border-bottom:2px solid #444;padding-bottom:.2em}
h2{border-bottom:1px solid #bbb;margin-top:2.2em;padding-bottom:.15em}
h3{margin-top:1.4em}
nav ol{columns:2}
.row{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}
figure{margin:0;flex:1 1 200px;max-width:420px}
figure.plot{max-width:560px;flex-basis:380px}
figure img{width:100%;height:auto;image-rendering:pixelated;border:1px solid #ccc;background:#000}
figure.plot img{image-rendering:auto;background:#fff}
figcaption{font-size:.88em;color:#444}
table{border-collapse:collapse;margin:.8em 0;font-size:.92em}
th,td{border:1px solid #ccc;padding:.25em .6em;text-align:left;vertical-align:top}
th{background:#f2f2f2}
td.num{font-variant-numeric:tabular-nums;text-align:right}
code{background:#f4f4f4;padding:0 .2em}
.note{background:#fff6d9;border-left:4px solid #e0b000;padding:.4em .8em}
img.broken{outline:4px solid red}
";

/// After load, mark images that failed to decode and dangling in-page links, and record the
/// counts on `<body>` (`data-broken-images`, `data-broken-links`) for headless checks.
const CHECK_SCRIPT: &str = "
window.addEventListener('load',function(){
  var bad=0,imgs=document.images;
  for(var i=0;i<imgs.length;i++){var m=imgs[i];if(!m.complete||m.naturalWidth===0){m.classList.add('broken');bad++;}}
  var dead=0,links=document.querySelectorAll('a[href^=\"#\"]');
  for(var j=0;j<links.length;j++){var id=links[j].getAttribute('href').slice(1);if(id&&!document.getElementById(id)){dead++;}}
  document.body.setAttribute('data-images',String(imgs.length));
  document.body.setAttribute('data-broken-images',String(bad));
  document.body.setAttribute('data-broken-links',String(dead));
  document.body.setAttribute('data-checked','yes');
});
";

fn looks_numeric(s: &str) -> bool {
    let t = s.trim();
    !t.is_empty()
        && t.chars()
            .all(|c| c.is_ascii_digit() || "+-.eE×%·".contains(c) || c == ' ')
        && t.chars().any(|c| c.is_ascii_digit())
}

fn block_html(out: &mut String, b: &Block) {
    match b {
        Block::Para(t) => {
            let _ = writeln!(out, "<p>{}</p>", inline_html(t));
        }
        Block::Heading(t) => {
            let _ = writeln!(out, "<h3>{}</h3>", inline_html(t));
        }
        Block::Note(t) => {
            let _ = writeln!(out, "<p class=\"note\">{}</p>", inline_html(t));
        }
        Block::List(items) => {
            out.push_str("<ul>\n");
            for i in items {
                let _ = writeln!(out, "<li>{}</li>", inline_html(i));
            }
            out.push_str("</ul>\n");
        }
        Block::Table(t) => {
            out.push_str("<table>\n<tr>");
            for h in &t.header {
                let _ = write!(out, "<th>{}</th>", inline_html(h));
            }
            out.push_str("</tr>\n");
            for r in &t.rows {
                out.push_str("<tr>");
                for c in r {
                    if looks_numeric(c) {
                        let _ = write!(out, "<td class=\"num\">{}</td>", inline_html(c));
                    } else {
                        let _ = write!(out, "<td>{}</td>", inline_html(c));
                    }
                }
                out.push_str("</tr>\n");
            }
            out.push_str("</table>\n");
        }
        Block::Figures(figs) => {
            out.push_str("<div class=\"row\">\n");
            for f in figs {
                let plot = f.src.contains("plots/");
                let _ = write!(
                    out,
                    "<figure{}><img src=\"{}\" alt=\"{}\"><figcaption>{}",
                    if plot { " class=\"plot\"" } else { "" },
                    escape_html(&url_path(&f.src)),
                    escape_html(&f.caption),
                    inline_html(&f.caption)
                );
                if let Some((label, href)) = &f.link {
                    let _ = write!(
                        out,
                        " (<a href=\"{}\">{}</a>)",
                        escape_html(&url_path(href)),
                        escape_html(label)
                    );
                }
                out.push_str("</figcaption></figure>\n");
            }
            out.push_str("</div>\n");
        }
    }
}

fn block_md(out: &mut String, b: &Block) {
    match b {
        Block::Para(t) => {
            let _ = writeln!(out, "{}\n", inline_md(t));
        }
        Block::Heading(t) => {
            let _ = writeln!(out, "### {t}\n");
        }
        Block::Note(t) => {
            let _ = writeln!(out, "> **Note.** {t}\n");
        }
        Block::List(items) => {
            for i in items {
                let _ = writeln!(out, "- {i}");
            }
            out.push('\n');
        }
        Block::Table(t) => {
            let _ = writeln!(
                out,
                "| {} |",
                t.header
                    .iter()
                    .map(|h| md_cell(h))
                    .collect::<Vec<_>>()
                    .join(" | ")
            );
            let _ = writeln!(
                out,
                "|{}",
                t.header.iter().map(|_| "---|").collect::<String>()
            );
            for r in &t.rows {
                let _ = writeln!(
                    out,
                    "| {} |",
                    r.iter().map(|c| md_cell(c)).collect::<Vec<_>>().join(" | ")
                );
            }
            out.push('\n');
        }
        Block::Figures(figs) => {
            // A one-row table keeps the images side by side on code hosts.
            let cells: Vec<String> = figs
                .iter()
                .map(|f| format!("![{}]({})", md_cell(&f.caption), url_path(&f.src)))
                .collect();
            let caps: Vec<String> = figs
                .iter()
                .map(|f| match &f.link {
                    Some((label, href)) => {
                        format!("{} ([{}]({}))", md_cell(&f.caption), label, url_path(href))
                    }
                    None => md_cell(&f.caption),
                })
                .collect();
            let _ = writeln!(out, "| {} |", cells.join(" | "));
            let _ = writeln!(out, "|{}", figs.iter().map(|_| "---|").collect::<String>());
            let _ = writeln!(out, "| {} |\n", caps.join(" | "));
        }
    }
}

impl Document {
    /// The page as self-contained HTML.
    pub fn to_html(&self) -> String {
        let mut out = String::new();
        let _ = write!(
            out,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{CSS}</style>\n<script>{CHECK_SCRIPT}</script>\n</head>\n<body>\n",
            escape_html(&self.title)
        );
        let _ = writeln!(out, "<h1>{}</h1>", escape_html(&self.title));
        for b in &self.intro {
            block_html(&mut out, b);
        }
        out.push_str("<nav><h2 id=\"contents\">Contents</h2>\n<ol>\n");
        for s in &self.sections {
            let _ = writeln!(
                out,
                "<li><a href=\"#{}\">{}</a></li>",
                escape_html(&s.id),
                escape_html(&s.title)
            );
        }
        out.push_str("</ol>\n</nav>\n");
        for s in &self.sections {
            let _ = writeln!(
                out,
                "<section id=\"{}\">\n<h2>{} <a href=\"#{}\" title=\"link to this section\">#</a></h2>",
                escape_html(&s.id),
                escape_html(&s.title),
                escape_html(&s.id)
            );
            for b in &s.blocks {
                block_html(&mut out, b);
            }
            out.push_str("<p><a href=\"#contents\">back to contents</a></p>\n</section>\n");
        }
        if !self.downloads.is_empty() {
            out.push_str("<h2 id=\"files\">Files</h2>\n<ul>\n");
            for (label, href) in &self.downloads {
                let _ = writeln!(
                    out,
                    "<li><a href=\"{}\">{}</a></li>",
                    escape_html(&url_path(href)),
                    escape_html(label)
                );
            }
            out.push_str("</ul>\n");
        }
        out.push_str("</body>\n</html>\n");
        out
    }

    /// The page as Markdown.
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# {}\n", self.title);
        for b in &self.intro {
            block_md(&mut out, b);
        }
        out.push_str("## Contents\n\n");
        for (i, s) in self.sections.iter().enumerate() {
            let _ = writeln!(out, "{}. [{}](#{})", i + 1, s.title, s.id);
        }
        out.push('\n');
        for s in &self.sections {
            // An explicit anchor: code hosts derive their own ids from the heading text.
            let _ = writeln!(out, "<a id=\"{}\"></a>\n\n## {}\n", s.id, s.title);
            for b in &s.blocks {
                block_md(&mut out, b);
            }
        }
        if !self.downloads.is_empty() {
            out.push_str("## Files\n\n");
            for (label, href) in &self.downloads {
                let _ = writeln!(out, "- [{label}]({})", url_path(href));
            }
            out.push('\n');
        }
        out
    }

    /// Every relative file the page refers to.
    pub fn files(&self) -> Vec<String> {
        let mut v: Vec<String> = self.sections.iter().flat_map(Section::files).collect();
        v.extend(self.downloads.iter().map(|d| d.1.clone()));
        v
    }
}

/// A number for a table: 4 significant digits, scientific notation outside [1e-3, 1e5).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() {
            "–".into()
        } else {
            format!("{x}")
        };
    }
    if x == 0.0 {
        return "0".into();
    }
    let a = x.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.3e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_escapes_text_and_links_every_section() {
        let mut s = Section::new("mach-bands", "Mach <bands>");
        s.para("a `b` & c");
        s.push(Block::Figures(vec![
            Figure::new("img/a b.png", "flat").with_link("SVG", "plots/x.svg"),
        ]));
        let d = Document {
            title: "T".into(),
            sections: vec![s],
            ..Default::default()
        };
        let h = d.to_html();
        assert!(h.contains("Mach &lt;bands&gt;"));
        assert!(h.contains("<code>b</code> &amp; c"));
        assert!(h.contains("href=\"#mach-bands\""));
        assert!(h.contains("src=\"img/a%20b.png\""));
        let m = d.to_markdown();
        assert!(m.contains("![flat](img/a%20b.png)"));
        assert_eq!(d.files(), vec!["img/a b.png", "plots/x.svg"]);
    }

    /// A citation of the model in prose links to the copy the report writes beside the page,
    /// in both formats; inside a code span it stays text.
    #[test]
    fn model_citations_link_to_the_report_copy() {
        let mut s = Section::new("s", "S");
        s.para("the closed form (docs/model.md §4), not `docs/model.md`");
        let d = Document {
            title: "T".into(),
            sections: vec![s],
            ..Default::default()
        };
        let h = d.to_html();
        assert!(
            h.contains("(<a href=\"model.md\">docs/model.md</a> §4)"),
            "{h}"
        );
        assert!(h.contains("<code>docs/model.md</code>"), "{h}");
        let m = d.to_markdown();
        assert!(m.contains("([docs/model.md](model.md) §4)"), "{m}");
        assert!(m.contains("`docs/model.md`"), "{m}");
    }

    #[test]
    fn numbers_keep_four_significant_digits() {
        assert_eq!(num(0.123456), "0.1235");
        assert_eq!(num(12.3456), "12.35");
        assert_eq!(num(1.0e-5), "1.000e-5");
        assert_eq!(num(0.0), "0");
    }
}
