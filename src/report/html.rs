//! `report.html`: one self-contained page (inline CSS and SVG, no script, no external
//! resource).

use super::document::{code_spans, Block, Table};

/// `&`, `<`, `>` and `"` as HTML entities.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page's style sheet.
const STYLE: &str = "body{font-family:sans-serif;max-width:1280px;margin:2em auto;padding:0 1em;\
color:#222;line-height:1.45}\
table{border-collapse:collapse;margin:0.6em 0 1.2em;font-size:0.92em}\
th,td{border:1px solid #ccc;padding:0.25em 0.6em;text-align:right;white-space:nowrap}\
.text{text-align:left}\
thead th{background:#f2f2f2}\
tbody tr:nth-child(even){background:#fafafa}\
figure{margin:1em 0 1.6em}figure svg{max-width:100%;height:auto}\
figcaption{font-size:0.92em;color:#444}\
code,pre{background:#f4f4f4;font-size:0.9em}pre{padding:0.6em;overflow-x:auto}\
details{margin:0.4em 0 1em}summary{cursor:pointer}";

/// The HTML page of the blocks, titled `title`.
pub fn render(title: &str, blocks: &[Block]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        escape(title)
    );
    for block in blocks {
        out.push_str(&render_block(block));
    }
    out.push_str("</body>\n</html>\n");
    out
}

fn render_block(block: &Block) -> String {
    match block {
        Block::Heading { level, text } => format!("<h{level}>{}</h{level}>\n", inline(text)),
        Block::Paragraph(text) => format!("<p>{}</p>\n", inline(text)),
        Block::List(items) => {
            let items: String = items
                .iter()
                .map(|i| format!("<li>{}</li>\n", inline(i)))
                .collect();
            format!("<ul>\n{items}</ul>\n")
        }
        Block::Table(table) => table_html(table),
        Block::Figure(f) => format!(
            "<figure>\n{}<figcaption>{}</figcaption>\n</figure>\n",
            f.svg,
            inline(&f.caption)
        ),
        Block::Pre(text) => format!("<pre>{}</pre>\n", escape(text.trim_end())),
        Block::Details { summary, code, .. } => format!(
            "<details><summary>{}</summary>\n<pre><code>{}</code></pre>\n</details>\n",
            inline(summary),
            escape(code.trim_end())
        ),
    }
}

/// Escaped text with backtick spans as `<code>`.
pub(super) fn inline(text: &str) -> String {
    code_spans(text)
        .map(|(is_code, piece)| match is_code {
            true => format!("<code>{}</code>", escape(piece)),
            false => escape(piece),
        })
        .collect()
}

/// An HTML `<table>`; emphasised cells are `<strong>`.
pub fn table_html(table: &Table) -> String {
    let class = |i: usize| {
        if table.left[i] {
            r#" class="text""#
        } else {
            ""
        }
    };
    let mut out = String::from("<table>\n<thead><tr>");
    for (i, h) in table.header.iter().enumerate() {
        out.push_str(&format!("<th{}>{}</th>", class(i), escape(h)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &table.rows {
        out.push_str("<tr>");
        for (i, c) in row.iter().enumerate() {
            let text = inline(&c.text);
            match c.strong {
                true => out.push_str(&format!("<td{}><strong>{text}</strong></td>", class(i))),
                false => out.push_str(&format!("<td{}>{text}</td>", class(i))),
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("<v^2> & \"F\""), "&lt;v^2&gt; &amp; &quot;F&quot;");
    }
}
