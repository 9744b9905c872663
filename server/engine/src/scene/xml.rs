//! A thin layer over `roxmltree` that reports every problem with file, line and the rule broken,
//! and applies DualSPHysics's conventions for disabled items and cosmetic attributes.
//!
//! Problems that do not stop the reading (an unknown attribute or element, a feature surfzone
//! lacks) are collected in the reading's [`Ctx`] and reported together at the end, so one
//! `surfzone check` names everything a case needs. An attribute whose value starts with `#` is a
//! GenCase expression (`super::expr`), evaluated with the variables defined so far.

use super::expr::Vars;
use crate::error::SceneError;
use glam::DVec3;
use roxmltree::Node;
use std::cell::RefCell;

/// Attributes DualSPHysics uses only for people: accepted everywhere, ignored (`cmt` is the
/// short form GenCase's own files use).
/// `if` is GenCase's condition on any command, evaluated where the command runs.
/// `rem`, `objname` and `objtype` are notes and names DesignSPHysics and users attach to commands.
const COSMETIC: &[&str] = &[
    "comment",
    "units_comment",
    "active",
    "cmt",
    "if",
    "rem",
    "objname",
    "objtype",
];

/// The state of one reading: GenCase variables, the problems found so far, and storage for
/// attribute values computed from expressions.
#[derive(Default)]
pub struct Ctx {
    pub vars: RefCell<Vars>,
    errors: RefCell<Vec<SceneError>>,
    warnings: RefCell<Vec<String>>,
    values: typed_arena::Arena<String>,
    /// The most lattice nodes a `<definition>` may ask for (0: the reader's own bound).
    pub max_nodes: std::cell::Cell<usize>,
}

impl Ctx {
    /// Records a problem that does not stop the reading.
    pub fn soft(&self, e: SceneError) {
        self.errors.borrow_mut().push(e);
    }

    /// The problems recorded so far, in the order of the file, without repeats.
    pub fn take_errors(&self) -> Vec<SceneError> {
        let mut v = std::mem::take(&mut *self.errors.borrow_mut());
        v.sort_by_key(|e| (e.line, e.column));
        v.dedup();
        v
    }

    pub fn take_warnings(&self) -> Vec<String> {
        std::mem::take(&mut *self.warnings.borrow_mut())
    }

    pub fn warn_at(&self, line: u32, column: u32, message: impl Into<String>) {
        self.warnings
            .borrow_mut()
            .push(format!("line {line}:{column}: {}", message.into()));
    }
}

/// An element of a scene file, with the file name it came from for error messages.
#[derive(Clone, Copy)]
pub struct El<'a> {
    pub node: Node<'a, 'a>,
    pub file: &'a str,
    pub ctx: &'a Ctx,
}

pub type Result<T> = std::result::Result<T, SceneError>;

impl<'a> El<'a> {
    pub fn new(node: Node<'a, 'a>, file: &'a str, ctx: &'a Ctx) -> Self {
        El { node, file, ctx }
    }

    /// Records a problem that does not stop the reading (reported with the others at the end).
    pub fn soft(&self, e: SceneError) {
        self.ctx.soft(e);
    }

    /// A warning located at this element.
    pub fn warn(&self, message: impl Into<String>) {
        let pos = self.node.document().text_pos_at(self.node.range().start);
        self.ctx.warn_at(pos.row, pos.col, message);
    }

    pub fn name(&self) -> &'a str {
        self.node.tag_name().name()
    }

    fn error_at(&self, offset: usize, message: String) -> SceneError {
        let pos = self.node.document().text_pos_at(offset);
        SceneError::new(self.file, pos.row, pos.col, message)
    }

    /// An error located at this element.
    pub fn err(&self, message: impl Into<String>) -> SceneError {
        self.error_at(self.node.range().start, message.into())
    }

    /// An error located at one of this element's attributes (at the element if it is absent).
    pub fn attr_err(&self, attr: &str, message: impl Into<String>) -> SceneError {
        let offset = self
            .node
            .attributes()
            .find(|a| a.name() == attr)
            .map(|a| a.range().start)
            .unwrap_or(self.node.range().start);
        self.error_at(offset, message.into())
    }

    /// Rejects any attribute not in `allowed` (cosmetic ones and `_`-prefixed ones pass).
    pub fn check_attrs(&self, allowed: &[&str]) -> Result<()> {
        for a in self.node.attributes() {
            let n = a.name();
            // Notes for people: DualSPHysics reads none of them, misspelt or not (`unit_comment`).
            let note = n.ends_with("comment");
            if allowed.contains(&n) || COSMETIC.contains(&n) || n.starts_with('_') || note {
                continue;
            }
            let mut msg = format!("<{}>: unknown attribute '{n}'", self.name());
            if let Some(best) = closest(n, allowed) {
                msg.push_str(&format!(" (did you mean '{best}'?)"));
            } else if !allowed.is_empty() {
                msg.push_str(&format!(" (allowed: {})", allowed.join(", ")));
            } else {
                msg.push_str(" (this element takes no attributes)");
            }
            self.soft(self.attr_err(n, msg));
        }
        Ok(())
    }

    /// Whether the element is enabled: names starting with `_` and `active="false"` are skipped.
    pub fn is_active(&self) -> Result<bool> {
        if self.name().starts_with('_') {
            return Ok(false);
        }
        match self.value("active")? {
            None => Ok(true),
            Some(v) => parse_bool(v).ok_or_else(|| {
                self.attr_err(
                    "active",
                    format!("<{}> active=\"{v}\": expected true, false, 1 or 0", self.name()),
                )
            }),
        }
    }

    /// Enabled child elements, in document order (disabled ones are skipped as DualSPHysics does).
    pub fn children(&self) -> Result<Vec<El<'a>>> {
        let mut out = Vec::new();
        for n in self.node.children().filter(|n| n.is_element()) {
            let e = El::new(n, self.file, self.ctx);
            if e.is_active()? {
                out.push(e);
            }
        }
        Ok(out)
    }

    /// The single enabled child with this name, if any; a repeated one is an error.
    pub fn child(&self, name: &str) -> Result<Option<El<'a>>> {
        let mut found: Option<El<'a>> = None;
        for c in self.children()? {
            if c.name() == name {
                if found.is_some() {
                    return Err(c.err(format!("<{}>: <{name}> given twice", self.name())));
                }
                found = Some(c);
            }
        }
        Ok(found)
    }

    /// Like [`El::child`], but the child must be present.
    pub fn req_child(&self, name: &str) -> Result<El<'a>> {
        self.child(name)?
            .ok_or_else(|| self.err(format!("<{}>: missing required element <{name}>", self.name())))
    }

    /// Rejects child elements whose names are not in `allowed`.
    pub fn check_children(&self, allowed: &[&str]) -> Result<()> {
        for c in self.children()? {
            if !allowed.contains(&c.name()) {
                self.soft(unknown_element(&c, self, allowed));
            }
        }
        Ok(())
    }

    /// An attribute's value as written, with no expression evaluated.
    pub fn raw_attr(&self, name: &str) -> Option<&'a str> {
        self.node.attribute(name)
    }

    /// An attribute's value; a `#` expression is evaluated (an error in it is recorded and the
    /// value taken as absent: use [`El::value`] where the caller must stop).
    pub fn attr(&self, name: &str) -> Option<&'a str> {
        match self.value(name) {
            Ok(v) => v,
            Err(e) => {
                self.soft(e);
                None
            }
        }
    }

    /// An attribute's value, a `#` expression evaluated with the variables defined so far.
    pub fn value(&self, name: &str) -> Result<Option<&'a str>> {
        let Some(raw) = self.node.attribute(name) else {
            return Ok(None);
        };
        let Some(expr) = raw.trim_start().strip_prefix('#') else {
            return Ok(Some(raw));
        };
        let v = self.ctx.vars.borrow().eval(expr).map_err(|why| {
            self.attr_err(
                name,
                format!("<{}> {name}=\"{raw}\": GenCase expression: {why}", self.name()),
            )
        })?;
        Ok(Some(self.ctx.values.alloc(super::expr::format_value(v)).as_str()))
    }

    pub fn req_attr(&self, name: &str) -> Result<&'a str> {
        self.value(name)?
            .ok_or_else(|| self.err(format!("<{}>: missing required attribute '{name}'", self.name())))
    }

    pub fn opt_f64(&self, name: &str) -> Result<Option<f64>> {
        match self.value(name)? {
            None => Ok(None),
            Some(v) => parse_f64(v).map(Some).ok_or_else(|| {
                self.attr_err(
                    name,
                    format!("<{}> {name}=\"{v}\": expected a finite number", self.name()),
                )
            }),
        }
    }

    pub fn f64(&self, name: &str) -> Result<f64> {
        self.req_attr(name)?;
        Ok(self.opt_f64(name)?.unwrap_or_default())
    }

    pub fn opt_bool(&self, name: &str) -> Result<Option<bool>> {
        match self.value(name)? {
            None => Ok(None),
            Some(v) => parse_bool(v).map(Some).ok_or_else(|| {
                self.attr_err(
                    name,
                    format!("<{}> {name}=\"{v}\": expected true, false, 1 or 0", self.name()),
                )
            }),
        }
    }

    pub fn opt_i64(&self, name: &str) -> Result<Option<i64>> {
        match self.value(name)? {
            None => Ok(None),
            Some(v) => parse_i64(v)
                .map(Some)
                .ok_or_else(|| self.attr_err(name, format!("<{}> {name}=\"{v}\": expected an integer", self.name()))),
        }
    }

    pub fn i64(&self, name: &str) -> Result<i64> {
        self.req_attr(name)?;
        Ok(self.opt_i64(name)?.unwrap_or_default())
    }

    /// A point or vector written as `x="" y="" z=""`; missing components are an error.
    pub fn xyz(&self) -> Result<DVec3> {
        self.check_attrs(&["x", "y", "z"])?;
        Ok(DVec3::new(self.f64("x")?, self.f64("y")?, self.f64("z")?))
    }

    /// Like [`El::xyz`] where missing components default to 0 (DualSPHysics's motion vectors).
    pub fn xyz_or_zero(&self) -> Result<DVec3> {
        self.check_attrs(&["x", "y", "z"])?;
        Ok(DVec3::new(
            self.opt_f64("x")?.unwrap_or(0.0),
            self.opt_f64("y")?.unwrap_or(0.0),
            self.opt_f64("z")?.unwrap_or(0.0),
        ))
    }

    /// Like [`El::xyz_or_zero`], on an element that also carries the attributes `extra`.
    pub fn xyz_or_zero_of(&self, extra: &[&str]) -> Result<DVec3> {
        let mut allowed = vec!["x", "y", "z"];
        allowed.extend_from_slice(extra);
        self.check_attrs(&allowed)?;
        Ok(DVec3::new(
            self.opt_f64("x")?.unwrap_or(0.0),
            self.opt_f64("y")?.unwrap_or(0.0),
            self.opt_f64("z")?.unwrap_or(0.0),
        ))
    }

    /// The element's text content, trimmed.
    pub fn text(&self) -> &'a str {
        self.node.text().unwrap_or("").trim()
    }
}

/// The error for an element that is not allowed where it stands.
pub fn unknown_element(child: &El, parent: &El, allowed: &[&str]) -> SceneError {
    let n = child.name();
    if super::dsph_names::is_dualsphysics_element(n) {
        return child.err(format!(
            "<{n}> inside <{}> is a DualSPHysics feature surfzone does not implement yet",
            parent.name()
        ));
    }
    let mut msg = format!("<{n}> is not supported inside <{}>", parent.name());
    if let Some(best) = closest(n, allowed) {
        msg.push_str(&format!(" (did you mean <{best}>?)"));
    } else if !allowed.is_empty() {
        msg.push_str(&format!(" (supported: {})", allowed.join(", ")));
    }
    child.err(msg)
}

/// The closest name by edit distance, when it is close enough to be a plausible typo.
pub fn closest<'n>(name: &str, candidates: &[&'n str]) -> Option<&'n str> {
    let lower = name.to_ascii_lowercase();
    candidates
        .iter()
        .map(|c| (strsim::damerau_levenshtein(&lower, &c.to_ascii_lowercase()), *c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

pub fn parse_bool(v: &str) -> Option<bool> {
    match v.trim().to_ascii_lowercase().as_str() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// An integer; a number with no fraction written as a float (`2.0`, or an expression's
/// result) counts, as TinyXML's reading of it in DualSPHysics does.
pub fn parse_i64(v: &str) -> Option<i64> {
    let t = v.trim();
    t.parse::<i64>().ok().or_else(|| {
        parse_f64(t)
            .filter(|x| x.fract() == 0.0 && x.abs() < 9e15)
            .map(|x| x as i64)
    })
}

pub fn parse_f64(v: &str) -> Option<f64> {
    v.trim().parse::<f64>().ok().filter(|x| x.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_finds_typos() {
        assert_eq!(closest("Vsico", &["Visco", "Kernel", "TimeMax"]), Some("Visco"));
        assert_eq!(closest("Zzzzzz", &["Visco", "Kernel"]), None);
    }
}
