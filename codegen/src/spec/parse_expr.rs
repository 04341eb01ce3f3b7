//! The spec's expression language: `+ - * /number ^integer`, parentheses, numbers, symbol names.

use crate::expr::NumPoly;

/// Parses `text` into a polynomial over the symbols, resolving names with `lookup`.
pub fn parse_polynomial(
    text: &str,
    lookup: &dyn Fn(&str) -> Option<u16>,
) -> Result<NumPoly, String> {
    let tokens = tokenize(text)?;
    let mut parser = Parser {
        tokens,
        pos: 0,
        lookup,
    };
    let value = parser.sum()?;
    if parser.pos != parser.tokens.len() {
        return Err(format!(
            "unexpected {} in expression {text:?}",
            parser.describe()
        ));
    }
    Ok(value)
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
                .map_err(|_| format!("bad number {literal:?} in expression {text:?}"))?;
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
            return Err(format!("unexpected character {c:?} in expression {text:?}"));
        }
    }
    Ok(tokens)
}

struct Parser<'a> {
    tokens: Vec<Token>,
    pos: usize,
    lookup: &'a dyn Fn(&str) -> Option<u16>,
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

    fn sum(&mut self) -> Result<NumPoly, String> {
        let mut value = self.product()?;
        loop {
            if self.eat('+') {
                value = value.add(&self.product()?);
            } else if self.eat('-') {
                value = value.add(&self.product()?.scale(-1.0));
            } else {
                return Ok(value);
            }
        }
    }

    fn product(&mut self) -> Result<NumPoly, String> {
        let mut value = self.unary()?;
        loop {
            if self.eat('*') {
                value = value.mul(&self.unary()?);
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

    fn unary(&mut self) -> Result<NumPoly, String> {
        if self.eat('-') {
            return Ok(self.unary()?.scale(-1.0));
        }
        if self.eat('+') {
            return self.unary();
        }
        self.power()
    }

    fn power(&mut self) -> Result<NumPoly, String> {
        let base = self.atom()?;
        if !self.eat('^') {
            return Ok(base);
        }
        match self.peek().cloned() {
            Some(Token::Number(n)) if n.fract() == 0.0 && (0.0..=64.0).contains(&n) => {
                self.pos += 1;
                let mut value = NumPoly::constant(1.0);
                for _ in 0..(n as u32) {
                    value = value.mul(&base);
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
                self.pos += 1;
                let value = self.sum()?;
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
