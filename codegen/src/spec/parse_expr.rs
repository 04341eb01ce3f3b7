//! The spec's expression language: `+ - * /number ^integer`, parentheses, numbers, symbol names.
//!
//! Expressions are expanded into polynomials as they are parsed, within the bounds of
//! `limits`: nesting depth, total degree, term count, the expansion work of the whole spec and
//! the magnitude of every number and coefficient. Unary signs are read in a loop, so only
//! parentheses nest.

use super::limits::{
    MAX_DEGREE, MAX_EXPANSION_WORK, MAX_EXPRESSION_DEPTH, MAX_MAGNITUDE, MAX_TERMS,
    magnitude_problem,
};
use crate::expr::NumPoly;

/// How many term-by-term products the expressions of one spec may still take to expand (see
/// `limits::MAX_EXPANSION_WORK`).
#[derive(Clone, Copy, Debug)]
pub struct ExpansionBudget {
    remaining: u64,
}

impl Default for ExpansionBudget {
    fn default() -> Self {
        Self {
            remaining: MAX_EXPANSION_WORK,
        }
    }
}

/// Parses `text` into a polynomial over the symbols, resolving names with `lookup`.
pub fn parse_polynomial(
    text: &str,
    lookup: &dyn Fn(&str) -> Option<u16>,
) -> Result<NumPoly, String> {
    parse_polynomial_within(text, lookup, &mut ExpansionBudget::default())
}

/// [`parse_polynomial`], charging the expansion to `budget` (shared by one spec's expressions).
pub fn parse_polynomial_within(
    text: &str,
    lookup: &dyn Fn(&str) -> Option<u16>,
    budget: &mut ExpansionBudget,
) -> Result<NumPoly, String> {
    let tokens = tokenize(text)?;
    let mut parser = Parser {
        tokens,
        pos: 0,
        depth: 0,
        lookup,
        budget,
    };
    let value = parser.sum()?;
    if parser.pos != parser.tokens.len() {
        return Err(format!(
            "unexpected {} in expression {}",
            parser.describe(),
            shown(text)
        ));
    }
    for c in value.terms.values() {
        if let Some(problem) = magnitude_problem(*c) {
            return Err(format!(
                "a coefficient of the expanded expression: {problem}"
            ));
        }
    }
    Ok(value)
}

/// The expression as messages quote it: escaped, and cut after 80 characters.
fn shown(text: &str) -> String {
    const SHOWN: usize = 80;
    match text.char_indices().nth(SHOWN) {
        Some((cut, _)) => format!("{:?}… ({} bytes)", &text[..cut], text.len()),
        None => format!("{text:?}"),
    }
}

/// Total degree: the largest sum of exponents of a term.
fn degree(p: &NumPoly) -> u32 {
    p.terms
        .keys()
        .map(|m| m.iter().map(|&(_, e)| u32::from(e)).sum::<u32>())
        .max()
        .unwrap_or(0)
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Op(char),
}

fn tokenize(text: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if "+-*/^()".contains(c) {
            tokens.push(Token::Op(c));
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 = literal
                .parse()
                .map_err(|_| format!("bad number {literal:?} in expression {}", shown(text)))?;
            if value > MAX_MAGNITUDE {
                return Err(format!(
                    "the number {literal:?} is beyond the limit of {MAX_MAGNITUDE:e} in magnitude"
                ));
            }
            tokens.push(Token::Number(value));
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len()
                && (chars[i].is_alphanumeric() || chars[i] == '_' || chars[i] == '.')
            {
                i += 1;
            }
            tokens.push(Token::Name(chars[start..i].iter().collect()));
        } else {
            return Err(format!(
                "unexpected character {c:?} in expression {}",
                shown(text)
            ));
        }
    }
    Ok(tokens)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    /// Open parentheses around the current position.
    depth: usize,
    lookup: &'a dyn Fn(&str) -> Option<u16>,
    budget: &'a mut ExpansionBudget,
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }

    fn describe(&self) -> String {
        match self.peek() {
            Some(Token::Number(n)) => format!("number {n}"),
            Some(Token::Name(n)) => format!("name {n:?}"),
            Some(Token::Op(c)) => format!("{c:?}"),
            None => "end of expression".to_string(),
        }
    }

    fn eat(&mut self, op: char) -> bool {
        if self.peek() == Some(&Token::Op(op)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// `value += sign · other`, in place (a long sum stays linear).
    fn accumulate(value: &mut NumPoly, other: NumPoly, sign: f64) -> Result<(), String> {
        for (m, c) in other.terms {
            *value.terms.entry(m).or_insert(0.0) += sign * c;
        }
        value.terms.retain(|_, c| *c != 0.0);
        if value.terms.len() > MAX_TERMS {
            return Err(format!(
                "the expression expands to more than {MAX_TERMS} terms, the limit"
            ));
        }
        Ok(())
    }

    /// `a · b`, within the degree, term and work limits.
    fn multiply(&mut self, a: &NumPoly, b: &NumPoly) -> Result<NumPoly, String> {
        let degree = degree(a) + degree(b);
        if degree > MAX_DEGREE {
            return Err(format!(
                "the expression reaches degree {degree}, beyond the limit of {MAX_DEGREE}"
            ));
        }
        let work = (a.terms.len() as u64).saturating_mul(b.terms.len() as u64);
        if work > self.budget.remaining {
            return Err(format!(
                "expanding the spec's expressions takes more than {MAX_EXPANSION_WORK} \
                 term products, the limit"
            ));
        }
        self.budget.remaining -= work;
        let product = a.mul(b);
        if product.terms.len() > MAX_TERMS {
            return Err(format!(
                "the expression expands to more than {MAX_TERMS} terms, the limit"
            ));
        }
        Ok(product)
    }

    fn sum(&mut self) -> Result<NumPoly, String> {
        let mut value = self.product()?;
        loop {
            if self.eat('+') {
                let term = self.product()?;
                Self::accumulate(&mut value, term, 1.0)?;
            } else if self.eat('-') {
                let term = self.product()?;
                Self::accumulate(&mut value, term, -1.0)?;
            } else {
                return Ok(value);
            }
        }
    }

    fn product(&mut self) -> Result<NumPoly, String> {
        let mut value = self.unary()?;
        loop {
            if self.eat('*') {
                let factor = self.unary()?;
                value = self.multiply(&value, &factor)?;
            } else if self.eat('/') {
                let divisor = self.unary()?;
                match divisor.as_constant() {
                    Some(d) if d != 0.0 => value = value.scale(1.0 / d),
                    Some(_) => return Err("division by zero".to_string()),
                    None => {
                        return Err(
                            "division by an expression containing symbols is not polynomial"
                                .to_string(),
                        );
                    }
                }
            } else {
                return Ok(value);
            }
        }
    }

    /// Leading signs, read in a loop: `--x` is x, `-x^2` is −(x²).
    fn unary(&mut self) -> Result<NumPoly, String> {
        let mut negative = false;
        loop {
            if self.eat('-') {
                negative = !negative;
            } else if !self.eat('+') {
                break;
            }
        }
        let value = self.power()?;
        Ok(if negative { value.scale(-1.0) } else { value })
    }

    fn power(&mut self) -> Result<NumPoly, String> {
        let base = self.atom()?;
        if !self.eat('^') {
            return Ok(base);
        }
        match self.peek().cloned() {
            Some(Token::Number(n)) if n.fract() == 0.0 && (0.0..=64.0).contains(&n) => {
                self.pos += 1;
                let exponent = n as u32;
                let degree = degree(&base).saturating_mul(exponent);
                if degree > MAX_DEGREE {
                    return Err(format!(
                        "the expression reaches degree {degree}, beyond the limit of {MAX_DEGREE}"
                    ));
                }
                let mut value = NumPoly::constant(1.0);
                for _ in 0..exponent {
                    value = self.multiply(&value, &base)?;
                }
                Ok(value)
            }
            _ => Err(format!(
                "the exponent after '^' must be an integer from 0 to 64, found {}",
                self.describe()
            )),
        }
    }

    fn atom(&mut self) -> Result<NumPoly, String> {
        match self.peek().cloned() {
            Some(Token::Number(n)) => {
                self.pos += 1;
                Ok(NumPoly::constant(n))
            }
            Some(Token::Name(name)) => {
                self.pos += 1;
                match (self.lookup)(&name) {
                    Some(index) => Ok(NumPoly::symbol(index)),
                    None => Err(format!("unknown symbol {name:?}")),
                }
            }
            Some(Token::Op('(')) => {
                if self.depth == MAX_EXPRESSION_DEPTH {
                    return Err(format!(
                        "parentheses nested deeper than {MAX_EXPRESSION_DEPTH}, the limit"
                    ));
                }
                self.pos += 1;
                self.depth += 1;
                let value = self.sum()?;
                self.depth -= 1;
                if !self.eat(')') {
                    return Err(format!("expected ')', found {}", self.describe()));
                }
                Ok(value)
            }
            _ => Err(format!(
                "expected a number, a symbol or '(', found {}",
                self.describe()
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lookup(name: &str) -> Option<u16> {
        match name {
            "l" => Some(0),
            "m" => Some(1),
            _ => None,
        }
    }

    #[test]
    fn expands_products_and_powers() {
        let p = parse_polynomial("m*(l/2)^2 - 3*(l + 1) + 2e-1", &lookup).unwrap();
        assert_eq!(p.terms.get(&vec![(0, 2), (1, 1)]), Some(&0.25));
        assert_eq!(p.terms.get(&vec![(0, 1)]), Some(&-3.0));
        assert!((p.terms[&Vec::new()] - (-2.8)).abs() < 1e-15);
        assert!((p.eval(&[2.0, 5.0]) - (5.0 - 9.0 + 0.2)).abs() < 1e-12);
    }

    #[test]
    fn reports_bad_expressions() {
        assert!(
            parse_polynomial("l +", &lookup)
                .unwrap_err()
                .contains("end of expression")
        );
        assert!(
            parse_polynomial("l / m", &lookup)
                .unwrap_err()
                .contains("not polynomial")
        );
        assert!(
            parse_polynomial("l ^ 1.5", &lookup)
                .unwrap_err()
                .contains("integer")
        );
        assert!(
            parse_polynomial("k * 2", &lookup)
                .unwrap_err()
                .contains("\"k\"")
        );
        assert!(parse_polynomial("(l", &lookup).unwrap_err().contains("')'"));
        assert!(
            parse_polynomial("l $ 2", &lookup)
                .unwrap_err()
                .contains("'$'")
        );
    }
}
