//! XML as DualSPHysics reads it. DualSPHysics and GenCase parse case files with TinyXML, which
//! accepts what the XML standard refuses and users' files rely on: `<` and a bare `&` inside a
//! quoted attribute value (GenCase expressions such as `#eval(a<b,1,2)` or `a&&b`), `--` inside a
//! comment, a comment or blank lines before the `<?xml … ?>` declaration, and two attributes
//! with no space between them (`value="1"comment="…"`). This pass rewrites exactly those into
//! standard XML (`&lt;`, `&amp;`, a dash replaced by a space, the misplaced declaration blanked,
//! a space inserted) and says where, so the strict parser reads the rest unchanged. Line
//! numbers are kept; columns move only after an escaped character on its line.

/// The repaired text and one warning per repair, located by line and column.
pub struct Repaired {
    pub text: String,
    pub warnings: Vec<(u32, u32, String)>,
}

pub fn repair(src: &str) -> Repaired {
    let b = src.as_bytes();
    let mut out = String::with_capacity(src.len() + 16);
    let mut warnings = Vec::new();
    let mut i = 0;
    let mut last = 0; // bytes of src copied to out so far
    let pos = |off: usize| -> (u32, u32) {
        let before = &src[..off];
        let line = before.bytes().filter(|&c| c == b'\n').count() as u32 + 1;
        let col = (off - before.rfind('\n').map_or(0, |n| n + 1)) as u32 + 1;
        (line, col)
    };
    let mut seen_markup = false;
    while i < b.len() {
        if b[i] != b'<' {
            if b[i] == b'&' && !entity_at(&src[i..]) {
                out.push_str(&src[last..i]);
                out.push_str("&amp;");
                last = i + 1;
                let (l, c) = pos(i);
                warnings.push((l, c, "a bare '&' in text, escaped as TinyXML reads it".into()));
            }
            i += 1;
            continue;
        }
        let rest = &src[i..];
        if rest.starts_with("<!--") {
            seen_markup = true;
            let body_start = i + 4;
            let end = src[body_start..].find("-->").map(|e| body_start + e);
            let Some(end) = end else { break };
            let body = &src[body_start..end];
            if body.contains("--") || body.ends_with('-') {
                let mut fixed: Vec<u8> = body.bytes().collect();
                let n = fixed.len();
                for k in 0..n {
                    let next_dash = k + 1 < n && body.as_bytes()[k + 1] == b'-';
                    let prev_dash = k > 0 && body.as_bytes()[k - 1] == b'-';
                    if body.as_bytes()[k] == b'-' && (next_dash || prev_dash || k + 1 == n) {
                        fixed[k] = b' ';
                    }
                }
                out.push_str(&src[last..body_start]);
                out.push_str(std::str::from_utf8(&fixed).unwrap_or(body));
                last = end;
                let (l, c) = pos(i);
                warnings.push((l, c, "'--' inside a comment (TinyXML accepts it; XML does not)".into()));
            }
            i = end + 3;
        } else if rest.starts_with("<?") {
            let end = rest.find("?>").map_or(b.len(), |e| i + e + 2);
            let is_decl = rest
                .strip_prefix("<?xml")
                .is_some_and(|r| r.starts_with(|c: char| c.is_whitespace()));
            if is_decl && (seen_markup || !src[..i].trim_start_matches('\u{feff}').trim().is_empty()) {
                out.push_str(&src[last..i]);
                out.extend(src[i..end].chars().map(|c| if c == '\n' { '\n' } else { ' ' }));
                last = end;
                let (l, c) = pos(i);
                warnings.push((
                    l,
                    c,
                    "the <?xml?> declaration is not the first thing in the file (TinyXML accepts it; XML does not)"
                        .into(),
                ));
            }
            i = end;
        } else if rest.starts_with("<![CDATA[") {
            i = rest.find("]]>").map_or(b.len(), |e| i + e + 3);
        } else if rest.starts_with("<!") {
            seen_markup = true;
            i = rest.find('>').map_or(b.len(), |e| i + e + 1);
        } else {
            // A tag: escape '<' and bare '&' inside its quoted values.
            seen_markup = true;
            let mut k = i + 1;
            let mut quote: Option<u8> = None;
            while k < b.len() {
                let c = b[k];
                match quote {
                    None if c == b'>' => break,
                    None if c == b'"' || c == b'\'' => quote = Some(c),
                    None => {}
                    Some(q) if c == q => {
                        quote = None;
                        // `a="1"b="2"`: TinyXML reads two attributes; XML wants a space.
                        if b.get(k + 1).is_some_and(|&n| n.is_ascii_alphabetic() || n == b'_') {
                            out.push_str(&src[last..=k]);
                            out.push(' ');
                            last = k + 1;
                            let (l, col) = pos(k + 1);
                            warnings.push((
                                l,
                                col,
                                "no space between two attributes (TinyXML accepts it; XML does not)".into(),
                            ));
                        }
                    }
                    Some(_) if c == b'<' || (c == b'&' && !entity_at(&src[k..])) => {
                        out.push_str(&src[last..k]);
                        out.push_str(if c == b'<' { "&lt;" } else { "&amp;" });
                        last = k + 1;
                        let (l, col) = pos(k);
                        warnings.push((
                            l,
                            col,
                            format!(
                                "'{}' inside a quoted attribute value, escaped as TinyXML reads it",
                                c as char
                            ),
                        ));
                    }
                    Some(_) => {}
                }
                k += 1;
            }
            i = k + 1;
        }
    }
    out.push_str(&src[last.min(src.len())..]);
    Repaired { text: out, warnings }
}

/// Whether `s` (starting at '&') begins an XML entity or character reference.
fn entity_at(s: &str) -> bool {
    let body = &s[1..];
    let Some(end) = body.find(';') else { return false };
    let name = &body[..end];
    if let Some(num) = name.strip_prefix('#') {
        return match num.strip_prefix('x') {
            Some(h) => !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()),
            None => !num.is_empty() && num.chars().all(|c| c.is_ascii_digit()),
        };
    }
    !name.is_empty() && name.len() <= 32 && name.chars().all(|c| c.is_ascii_alphanumeric())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_xml_is_untouched() {
        let s = "<?xml version=\"1.0\"?>\n<!-- a comment -->\n<case a=\"x &amp; y\"><b c='1'/></case>";
        let r = repair(s);
        assert_eq!(r.text, s);
        assert!(r.warnings.is_empty());
    }

    #[test]
    fn tinyxml_leniencies_are_repaired_and_located() {
        let s = "<!-- made by hand -->\n<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<case>\n  <!-- old -- value -->\n  <p v=\"#eval(a<b && c,1,2)\"/>\n  <w value=\"3.5\"comment=\"x\"/>\n</case>\n";
        let r = repair(s);
        assert!(roxmltree::Document::parse(&r.text).is_ok(), "{}", r.text);
        let doc = roxmltree::Document::parse(&r.text).unwrap();
        let p = doc.descendants().find(|n| n.has_tag_name("p")).unwrap();
        assert_eq!(p.attribute("v"), Some("#eval(a<b && c,1,2)"));
        assert_eq!(doc.text_pos_at(p.range().start).row, 5, "lines are kept");
        let lines: Vec<u32> = r.warnings.iter().map(|w| w.0).collect();
        let w = doc.descendants().find(|n| n.has_tag_name("w")).unwrap();
        assert_eq!((w.attribute("value"), w.attribute("comment")), (Some("3.5"), Some("x")));
        assert_eq!(lines, vec![2, 4, 5, 5, 5, 6]);
    }
}
