//! `report.md`: GitHub-flavoured Markdown; figures are linked from `figures/`.
//!
//! The blocks' text holds names, descriptions, paths and run.json strings from result
//! directories other people made, so it is written as text, never as markup, whatever a
//! renderer allows: outside backtick spans every piece goes through [`escape_markdown`] (as
//! report.html escapes every piece for HTML), code spans and fenced blocks are fenced so that
//! nothing inside can close them, and the one raw HTML line (a scene file's `<summary>`) is
//! HTML-escaped. The markup is bilayer's own: heading marks, list dashes, table rules, bold
//! cells, fences and the `<details>` element.

use super::document::{code_spans, Block, Table};

/// The Markdown text of the blocks.
pub fn render(blocks: &[Block]) -> String {
    let mut out = String::new();
    for block in blocks {
        out.push_str(&render_block(block));
        out.push('\n');
    }
    out
}

fn render_block(block: &Block) -> String {
    match block {
        Block::Heading { level, text } => {
            format!("{} {}\n", "#".repeat(*level as usize), inline(text, false))
        }
        Block::Paragraph(text) => format!("{}\n", line_start(&inline(text, false))),
        Block::List(items) => items
            .iter()
            .map(|i| format!("- {}\n", line_start(&inline(i, false))))
            .collect(),
        Block::Table(table) => table_markdown(table),
        Block::Figure(f) => format!(
            "![{caption}](figures/{})\n\n*{caption}*\n",
            link_target(&f.file_name),
            caption = inline(&f.caption, false)
        ),
        Block::Pre(text) => fenced("text", text),
        Block::Details {
            summary,
            language,
            code,
        } => format!(
            "<details><summary>{}</summary>\n\n{}\n</details>\n",
            super::html::inline(&one_line(summary)),
            fenced(language, code)
        ),
    }
}

/// A GitHub-flavoured Markdown table; every cell is escaped, `|` included.
pub fn table_markdown(table: &Table) -> String {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    let mut out = line(table.header.iter().map(|h| inline(h, true)).collect());
    let rule = table
        .left
        .iter()
        .map(|&left| if left { "---" } else { "---:" }.to_string())
        .collect();
    out.push_str(&line(rule));
    for row in &table.rows {
        let cells = row
            .iter()
            .map(|c| match c.strong {
                true => format!("**{}**", inline(&c.text, true)),
                false => inline(&c.text, true),
            })
            .collect();
        out.push_str(&line(cells));
    }
    out
}

/// `text` as one line: line breaks become spaces (a block's text never starts a new block).
fn one_line(text: &str) -> String {
    text.replace(['\n', '\r'], " ")
}

/// The Markdown of a block's text: on one line, the pieces between backticks as code spans
/// (as report.html shows them), every other piece through [`escape_markdown`]. In a table
/// cell (`in_cell`) a `|` inside a code span is escaped too, as GFM tables need.
fn inline(text: &str, in_cell: bool) -> String {
    code_spans(&one_line(text))
        .map(|(is_code, piece)| match is_code {
            // An empty span would be a double backtick, which opens a longer span.
            true if piece.is_empty() => String::new(),
            true if in_cell => format!("`{}`", piece.replace('|', "\\|")),
            true => format!("`{piece}`"),
            false => escape_markdown(piece),
        })
        .collect()
}

/// Whether `c` is ASCII punctuation that Markdown gives meaning to anywhere in a line:
/// emphasis, code, links and images, headings' closing marks, strikethrough, table cells and
/// the backslash itself. (`<`, `>` and `&` become entities instead.)
fn is_markdown_punctuation(c: char) -> bool {
    matches!(
        c,
        '\\' | '`' | '*' | '_' | '[' | ']' | '!' | '#' | '~' | '|'
    )
}

/// Text from data as Markdown that shows it as it is: the ASCII punctuation Markdown gives
/// meaning to is backslash-escaped (an `_` inside a word, which cannot emphasise, is kept so
/// that names such as `full_cell` read as they are), and `<`, `>`, `&` are written as
/// entities, so no renderer sees a tag, a link, an image or an entity. Line breaks are left
/// to the caller (a block's text is made one line first).
pub fn escape_markdown(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len() + 8);
    for (i, &c) in chars.iter().enumerate() {
        let alnum_at = |j: Option<usize>| {
            j.and_then(|j| chars.get(j))
                .is_some_and(|c| c.is_alphanumeric())
        };
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '_' if alnum_at(i.checked_sub(1)) && alnum_at(Some(i + 1)) => out.push('_'),
            c if is_markdown_punctuation(c) => {
                out.push('\\');
                out.push(c);
            }
            c => out.push(c),
        }
    }
    out
}

/// An escaped line as the start of a paragraph or list item: a leading `-`, `+` or `=` (a
/// list item, a heading's underline) and the `.` or `)` after leading digits (an ordered
/// list) are backslash-escaped, so the text cannot make itself a block of another kind.
fn line_start(escaped: &str) -> String {
    if escaped.starts_with(['-', '+', '=']) {
        return format!("\\{escaped}");
    }
    let digits = escaped.len()
        - escaped
            .trim_start_matches(|c: char| c.is_ascii_digit())
            .len();
    match escaped[digits..].chars().next() {
        Some(mark @ ('.' | ')')) if digits > 0 => {
            format!("{}\\{mark}{}", &escaped[..digits], &escaped[digits + 1..])
        }
        _ => escaped.to_string(),
    }
}

/// A figure's file name as a link target: anything but letters, digits and `._-`
/// percent-encoded, so that no name can end the link or start another.
fn link_target(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for byte in name.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'.' | b'_' | b'-' => out.push(byte as char),
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    out
}

/// A fenced code block of `text`, its fence one backtick longer than the longest run of
/// backticks in the text (at least three), so that no line of the text can close it.
fn fenced(language: &str, text: &str) -> String {
    let (mut longest, mut run) = (0, 0);
    for c in text.chars() {
        run = if c == '`' { run + 1 } else { 0 };
        longest = longest.max(run);
    }
    let fence = "`".repeat((longest + 1).max(3));
    format!("{fence}{language}\n{}\n{fence}\n", text.trim_end())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn data_shows_as_text_and_bilayers_markup_stays() {
        assert_eq!(
            escape_markdown("<img src=x onerror=alert(1)> & [a](b) *c* full_cell _d_ \\ | #"),
            "&lt;img src=x onerror=alert(1)&gt; &amp; \\[a\\](b) \\*c\\* full_cell \\_d\\_ \\\\ \\| \\#"
        );
        assert_eq!(inline("a `x|<y>` b\nc", true), "a `x\\|<y>` b c");
        assert_eq!(inline("a `` b", false), "a  b");
        assert_eq!(line_start("- x"), "\\- x");
        assert_eq!(line_start("12. x"), "12\\. x");
        assert_eq!(line_start("12 x."), "12 x.");
        assert_eq!(link_target("s46-pdf.svg"), "s46-pdf.svg");
        assert_eq!(link_target("a) <b>"), "a%29%20%3Cb%3E");
    }

    #[test]
    fn a_fence_is_longer_than_any_backtick_run_it_holds() {
        let code = "a = 1\n# ```\n# ````` and <script>\n";
        let block = fenced("toml", code);
        assert!(block.starts_with("``````toml\n"), "{block}");
        assert!(block.ends_with("\n``````\n"), "{block}");
        assert_eq!(fenced("text", "x"), "```text\nx\n```\n");
    }

    proptest! {
        #[test]
        fn escaped_text_has_no_tag_and_no_unescaped_markup(s in any::<String>()) {
            let escaped = escape_markdown(&s);
            prop_assert!(!escaped.contains('<') && !escaped.contains('>'));
            let chars: Vec<char> = escaped.chars().collect();
            let mut i = 0;
            while i < chars.len() {
                if chars[i] == '\\' {
                    i += 2;
                    continue;
                }
                let intraword = chars[i] == '_'
                    && i > 0
                    && chars[i - 1].is_alphanumeric()
                    && chars.get(i + 1).is_some_and(|c| c.is_alphanumeric());
                prop_assert!(
                    !is_markdown_punctuation(chars[i]) || intraword,
                    "{:?} at {} of {:?}", chars[i], i, escaped
                );
                i += 1;
            }
        }
    }
}
