//! A TOML table being read: typed, range-checked keys with the location of each value, and
//! the messages that suggest the nearest known name.

use super::*;

/// A TOML table being read, with what it is called in messages.
pub(super) struct Table<'a, 'i> {
    pub(super) ctx: &'a Ctx<'a>,
    pub(super) map: &'a DeTable<'i>,
    /// Where a "missing key" error points: the table's header or inline braces.
    pub(super) span: Span,
    pub(super) what: String,
}

impl<'a, 'i> Table<'a, 'i> {
    pub(super) fn err(&self, span: Span, message: impl Into<String>) -> SceneError {
        self.ctx.err(span, message)
    }

    /// Rejects keys outside `allowed`, suggesting the nearest allowed one.
    pub(super) fn check_keys(&self, allowed: &[&str]) -> Result<()> {
        for (key, _) in self.map.iter() {
            let name: &str = key.get_ref();
            if !allowed.contains(&name) {
                let mut msg = format!("unknown key `{}` in {}", shown(name), self.what);
                if let Some(best) = did_you_mean(name, allowed) {
                    msg.push_str(&format!("; did you mean `{best}`?"));
                } else {
                    msg.push_str(&format!("; expected one of: {}", allowed.join(", ")));
                }
                return Err(self.err(key.span(), msg));
            }
        }
        Ok(())
    }

    pub(super) fn get(&self, key: &str) -> Option<&'a Spanned<DeValue<'i>>> {
        self.map.get(key)
    }

    pub(super) fn missing(&self, key: &str) -> SceneError {
        self.err(
            self.span.clone(),
            format!("missing key `{key}` in {}", self.what),
        )
    }

    pub(super) fn wrong_type(
        &self,
        key: &str,
        v: &Spanned<DeValue<'_>>,
        expected: &str,
    ) -> SceneError {
        self.err(
            v.span(),
            format!(
                "`{key}` must be {expected}, found {}",
                v.get_ref().type_str()
            ),
        )
    }

    pub(super) fn number(&self, key: &str) -> Result<Option<(f64, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let x = number_of(v.get_ref()).ok_or_else(|| self.wrong_type(key, v, "a number"))?;
        if !x.is_finite() {
            return Err(self.err(
                v.span(),
                format!("`{key}` must be finite, found {}", number(x)),
            ));
        }
        if x.abs() > crate::scene::MAX_MAGNITUDE {
            return Err(self.err(v.span(), too_large(key, x)));
        }
        Ok(Some((x, v.span())))
    }

    pub(super) fn finite(&self, key: &str) -> Result<Option<f64>> {
        Ok(self.number(key)?.map(|(x, _)| x))
    }

    pub(super) fn positive(&self, key: &str) -> Result<Option<Length>> {
        match self.number(key)? {
            None => Ok(None),
            Some((x, span)) if x <= 0.0 => Err(self.err(
                span,
                format!("`{key}` must be greater than 0, found {}", number(x)),
            )),
            Some((x, span)) => Length::new(x)
                .map(Some)
                .map_err(|m| self.err(span, format!("`{key}` {m}"))),
        }
    }

    pub(super) fn req<T>(&self, key: &str, v: Option<T>) -> Result<T> {
        v.ok_or_else(|| self.missing(key))
    }

    pub(super) fn integer(&self, key: &str, lo: u64, hi: u64) -> Result<Option<(u64, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Integer(i) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "an integer"));
        };
        let n = parse_integer(&i.to_string());
        match n {
            Some(n) if n >= lo as i128 && n <= hi as i128 => Ok(Some((n as u64, v.span()))),
            _ => Err(self.err(
                v.span(),
                format!("`{key}` = {i} is out of range: it must be in {lo}..={hi}"),
            )),
        }
    }

    pub(super) fn u32_in(&self, key: &str, lo: u32, hi: u32) -> Result<Option<u32>> {
        Ok(self
            .integer(key, lo as u64, hi as u64)?
            .map(|(n, _)| n as u32))
    }

    pub(super) fn bool(&self, key: &str) -> Result<Option<bool>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Ok(Some(*b)),
                _ => Err(self.wrong_type(key, v, "true or false")),
            },
        }
    }

    pub(super) fn array_of_numbers(
        &self,
        key: &str,
        len: usize,
    ) -> Result<Option<(Vec<f64>, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let expected = format!("an array of {len} numbers");
        let DeValue::Array(items) = v.get_ref() else {
            return Err(self.wrong_type(key, v, &expected));
        };
        if items.len() != len {
            return Err(self.err(
                v.span(),
                format!("`{key}` must be {expected}, found {} elements", items.len()),
            ));
        }
        let mut out = Vec::with_capacity(len);
        for item in items {
            let x = number_of(item.get_ref()).ok_or_else(|| {
                self.err(
                    item.span(),
                    format!(
                        "`{key}` must be {expected}, found an element of type {}",
                        item.get_ref().type_str()
                    ),
                )
            })?;
            if !x.is_finite() {
                return Err(self.err(
                    item.span(),
                    format!("`{key}` must be finite, found {}", number(x)),
                ));
            }
            if x.abs() > crate::scene::MAX_MAGNITUDE {
                return Err(self.err(item.span(), too_large(key, x)));
            }
            out.push(x);
        }
        Ok(Some((out, v.span())))
    }

    pub(super) fn vec3(&self, key: &str) -> Result<Option<(DVec3, Span)>> {
        Ok(self
            .array_of_numbers(key, 3)?
            .map(|(v, span)| (DVec3::new(v[0], v[1], v[2]), span)))
    }

    pub(super) fn point(&self, key: &str) -> Result<Option<DVec3>> {
        Ok(self.vec3(key)?.map(|(v, _)| v))
    }

    /// A non-zero vector, normalised.
    pub(super) fn direction(&self, key: &str) -> Result<Option<Direction>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => Direction::new(v)
                .map(Some)
                .map_err(|m| self.err(span, format!("`{key}` {m}"))),
        }
    }

    pub(super) fn positive_vec3(&self, key: &str) -> Result<Option<Extent3>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => Extent3::new(v).map(Some).map_err(|_| {
                self.err(
                    span,
                    format!(
                        "every component of `{key}` must be greater than 0, found {}",
                        vector(v)
                    ),
                )
            }),
        }
    }

    /// A colour with components in `[0, max]`.
    pub(super) fn color(&self, key: &str, max: f64) -> Result<Option<[f32; 3]>> {
        match self.vec3(key)? {
            None => Ok(None),
            Some((v, span)) => {
                if v.min_element() < 0.0 || v.max_element() > max {
                    return Err(self.err(
                        span,
                        format!(
                            "every component of `{key}` must be in [0, {max}], found {}",
                            vector(v)
                        ),
                    ));
                }
                Ok(Some([v.x as f32, v.y as f32, v.z as f32]))
            }
        }
    }

    pub(super) fn string(&self, key: &str) -> Result<Option<(&'a str, Span)>> {
        match self.get(key) {
            None => Ok(None),
            Some(v) => match v.get_ref() {
                DeValue::String(s) => Ok(Some((s.as_ref(), v.span()))),
                _ => Err(self.wrong_type(key, v, "a string")),
            },
        }
    }

    /// One of `names`, by index.
    pub(super) fn choice(&self, key: &str, names: &[&str]) -> Result<Option<usize>> {
        let Some((s, span)) = self.string(key)? else {
            return Ok(None);
        };
        if let Some(i) = names.iter().position(|n| *n == s) {
            return Ok(Some(i));
        }
        let mut msg = format!("unknown {key} \"{}\"", shown(s));
        match did_you_mean(s, names) {
            Some(best) => msg.push_str(&format!("; did you mean \"{best}\"?")),
            None => msg.push_str(&format!("; expected one of: {}", names.join(", "))),
        }
        Err(self.err(span, msg))
    }

    pub(super) fn table(&self, key: &str) -> Result<Option<Table<'a, 'i>>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Table(map) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "a table"));
        };
        Ok(Some(Table {
            ctx: self.ctx,
            map,
            span: self.key_span(key).unwrap_or_else(|| v.span()),
            what: format!("[{key}]"),
        }))
    }

    /// An array of tables (`[[key]]` or `key = [{...}, ...]`), and the array's span.
    pub(super) fn tables(&self, key: &str) -> Result<Option<(Vec<Table<'a, 'i>>, Span)>> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Array(items) = v.get_ref() else {
            return Err(self.wrong_type(key, v, "an array of tables"));
        };
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let DeValue::Table(map) = item.get_ref() else {
                return Err(self.err(
                    item.span(),
                    format!(
                        "every element of `{key}` must be a table, found {}",
                        item.get_ref().type_str()
                    ),
                ));
            };
            out.push(Table {
                ctx: self.ctx,
                map,
                span: item.span(),
                what: format!("{key} #{}", i + 1),
            });
        }
        Ok(Some((out, self.key_span(key).unwrap_or_else(|| v.span()))))
    }

    pub(super) fn key_span(&self, key: &str) -> Option<Span> {
        self.map
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map(|(k, _)| k.span())
    }
}

pub(super) fn too_large(key: &str, x: f64) -> String {
    format!(
        "`{key}` = {x:e} is out of range: magnitudes above {:e} do not fit the renderer's f32",
        crate::scene::MAX_MAGNITUDE
    )
}

pub(super) fn number_of(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => Some(f.to_string().replace('_', "").parse().unwrap_or(f64::NAN)),
        DeValue::Integer(i) => parse_integer(&i.to_string()).map(|n| n as f64),
        _ => None,
    }
}

pub(super) fn parse_integer(s: &str) -> Option<i128> {
    let s = s.replace('_', "");
    let (neg, digits) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s.strip_prefix('+').unwrap_or(&s)),
    };
    let (radix, digits) = match digits.get(..2) {
        Some("0x") => (16, &digits[2..]),
        Some("0o") => (8, &digits[2..]),
        Some("0b") => (2, &digits[2..]),
        _ => (10, digits),
    };
    let n = i128::from_str_radix(digits, radix).ok()?;
    Some(if neg { -n } else { n })
}

pub(super) fn did_you_mean<'n>(word: &str, names: &[&'n str]) -> Option<&'n str> {
    names
        .iter()
        .map(|n| (strsim::damerau_levenshtein(word, n), *n))
        .filter(|(d, n)| *d <= 2.max(n.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, n)| n)
}
