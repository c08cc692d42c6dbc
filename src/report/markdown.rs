//! `report.md`: GitHub-flavoured Markdown; figures are linked from `figures/`.

use super::document::{Block, Table};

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
            format!("{} {text}\n", "#".repeat(*level as usize))
        }
        Block::Paragraph(text) => format!("{text}\n"),
        Block::List(items) => items.iter().map(|i| format!("- {i}\n")).collect(),
        Block::Table(table) => table_markdown(table),
        Block::Figure(f) => format!(
            "![{}](figures/{})\n\n*{}*\n",
            f.caption, f.file_name, f.caption
        ),
        Block::Pre(text) => format!("```text\n{}\n```\n", text.trim_end()),
        Block::Details {
            summary,
            language,
            code,
        } => format!(
            "<details><summary>{summary}</summary>\n\n```{language}\n{}\n```\n\n</details>\n",
            code.trim_end()
        ),
    }
}

/// A GitHub-flavoured Markdown table; `|` in a cell is escaped.
pub fn table_markdown(table: &Table) -> String {
    let line = |cells: Vec<String>| format!("| {} |\n", cells.join(" | "));
    let mut out = line(table.header.iter().map(|h| escape_pipes(h)).collect());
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
                true => format!("**{}**", escape_pipes(&c.text)),
                false => escape_pipes(&c.text),
            })
            .collect();
        out.push_str(&line(cells));
    }
    out
}

fn escape_pipes(text: &str) -> String {
    text.replace('|', "\\|")
}
