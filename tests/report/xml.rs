//! A small well-formedness check of generated XML (SVG): balanced, properly nested tags,
//! quoted attributes, known entities, one root element.

/// Ok if `text` is well-formed; otherwise what is wrong and where (byte offset).
pub fn check(text: &str) -> Result<(), String> {
    let mut open: Vec<&str> = Vec::new();
    let mut roots = 0;
    let mut pos = 0;
    while let Some(lt) = text[pos..].find('<') {
        check_text(&text[pos..pos + lt], pos)?;
        let start = pos + lt + 1;
        let len = tag_length(&text[start..]).ok_or(format!("unterminated tag at {start}"))?;
        let tag = &text[start..start + len];
        pos = start + len + 1;
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            match open.pop() {
                Some(top) if top == name.trim() => continue,
                top => return Err(format!("</{name}> at {start} closes {top:?}")),
            }
        }
        let (name, self_closing) = element(tag).map_err(|e| format!("{e} at {start}"))?;
        if open.is_empty() {
            roots += 1;
        }
        if !self_closing {
            open.push(name);
        }
    }
    check_text(&text[pos..], pos)?;
    match (open.last(), roots) {
        (Some(name), _) => Err(format!("<{name}> never closed")),
        (None, 1) => Ok(()),
        (None, n) => Err(format!("{n} root elements")),
    }
}

/// Length of a tag's text up to its closing '>' (quotes respected).
fn tag_length(s: &str) -> Option<usize> {
    let mut quote = None;
    for (i, c) in s.char_indices() {
        match (quote, c) {
            (None, '"' | '\'') => quote = Some(c),
            (Some(q), _) if c == q => quote = None,
            (None, '>') => return Some(i),
            (None, '<') => return None,
            _ => {}
        }
    }
    None
}

/// The element's name and whether it closes itself; its attributes must be name="value".
fn element(tag: &str) -> Result<(&str, bool), String> {
    let self_closing = tag.ends_with('/');
    let body = tag.trim_end_matches('/');
    let name_len = body.find(char::is_whitespace).unwrap_or(body.len());
    let (name, mut rest) = body.split_at(name_len);
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_alphanumeric() || "-_:".contains(c))
    {
        return Err(format!("bad element name {name:?}"));
    }
    loop {
        rest = rest.trim_start();
        if rest.is_empty() {
            return Ok((name, self_closing));
        }
        let (attr, after) = rest
            .split_once('=')
            .ok_or(format!("attribute without value in <{name}>"))?;
        if attr.is_empty() || attr.contains(char::is_whitespace) {
            return Err(format!("bad attribute name {attr:?} in <{name}>"));
        }
        let after = after
            .strip_prefix('"')
            .ok_or(format!("unquoted attribute {attr} in <{name}>"))?;
        let (value, tail) = after
            .split_once('"')
            .ok_or(format!("unterminated {attr} in <{name}>"))?;
        check_text(value, 0)?;
        rest = tail;
    }
}

/// Character data: every '&' starts a known entity.
fn check_text(s: &str, offset: usize) -> Result<(), String> {
    for (i, _) in s.match_indices('&') {
        let entity = &s[i..];
        let known = ["&amp;", "&lt;", "&gt;", "&quot;", "&apos;"];
        if !known.iter().any(|k| entity.starts_with(k)) {
            return Err(format!("bare & at {}", offset + i));
        }
    }
    Ok(())
}
