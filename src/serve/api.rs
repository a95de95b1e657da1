//! The server's requests and answers, free of sockets: the page and its assets, the scenes'
//! controls, and the run, JSON, CSV and scene downloads of `POST /api/*`. Every request is
//! checked (its `Host` and `Origin`, its size, its steps, no file named) before any work.

use serde::Deserialize;

use crate::analysis;
use crate::error::Error;
use crate::output;
use crate::rollout::{self, RolloutOptions, StopAt};
use crate::scene::{self, Override, Scene};
use crate::Model;

use super::catalogue::{controls, Catalogue, ServedScene};
use super::jobs::{JobKind, Jobs};

/// Bounds on what one request may ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Most time steps of one rollout: the scene's end time over its dt.
    pub max_steps: usize,
    /// Most `set` entries in one request.
    pub max_sets: usize,
}

impl Default for Limits {
    /// 64 KiB, 25 000 steps (the shipped end time of 1.2 s at dt 0.05 ms; the record of a
    /// jump to landing is then about 12 MB of JSON), 200 changes.
    fn default() -> Limits {
        Limits {
            max_body_bytes: 64 * 1024,
            max_steps: 25_000,
            max_sets: 200,
        }
    }
}

/// A request as the server read it.
#[derive(Debug, Clone, Copy)]
pub struct Request<'a> {
    /// `GET`, `POST`, ...
    pub method: &'a str,
    /// The request target (`/api/run`, `/?x=1`).
    pub url: &'a str,
    /// The `Host` header.
    pub host: Option<&'a str>,
    /// The `Origin` header.
    pub origin: Option<&'a str>,
    /// The body (at most `max_body_bytes`; the server answers 413 itself beyond that).
    pub body: &'a [u8],
}

/// An answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// HTTP status.
    pub status: u16,
    /// Its `Content-Type`.
    pub content_type: &'static str,
    /// The body.
    pub body: Vec<u8>,
    /// A download's file name (`Content-Disposition: attachment`).
    pub filename: Option<String>,
}

impl Response {
    fn ok(content_type: &'static str, body: impl Into<Vec<u8>>) -> Response {
        Response {
            status: 200,
            content_type,
            body: body.into(),
            filename: None,
        }
    }

    /// An error answer: the message as plain text, in the CLI's words.
    pub fn error(status: u16, message: impl std::fmt::Display) -> Response {
        Response {
            status,
            content_type: "text/plain; charset=utf-8",
            body: format!("error: {message}\n").into_bytes(),
            filename: None,
        }
    }

    fn json(value: &serde_json::Value) -> Response {
        match serde_json::to_vec(value) {
            Ok(body) => Response::ok("application/json", body),
            Err(e) => Response::error(500, Error::internal(format!("JSON: {e}"))),
        }
    }
}

const INDEX_HTML: &str = include_str!("page/index.html");
const PAGE_JS: &str = include_str!("page/page.js");
const PAGE_CSS: &str = include_str!("page/page.css");

/// The body of `POST /api/run` (and of the downloads): the CLI's overrides.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRequest {
    /// `PATH=VALUE` changes, as `--set`, applied last and in order.
    #[serde(default)]
    pub set: Vec<String>,
    /// A served scene by name (default: the page's default scene).
    pub scene: Option<String>,
    /// A contact setting by name, as `--contact`.
    pub contact: Option<String>,
    /// The barbell load, kg, as `--load`.
    pub load: Option<f64>,
    /// The time step, s, as `--dt`.
    pub dt: Option<f64>,
    /// The torque-generator model, `A` or `B`, as `--model`.
    pub model: Option<scene::TorqueModel>,
    /// Where the rollout stops (default: at landing, as `squatjump run`).
    #[serde(default)]
    pub until: Until,
    /// The evaluations of a search (`/api/match`, `/api/optimize` only; default 300).
    pub budget: Option<usize>,
}

/// A search's evaluations when the request names none.
pub const DEFAULT_BUDGET: usize = 300;

/// Where a request's rollout stops.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Until {
    /// At landing, as `squatjump run`: the whole answer, flight included.
    #[default]
    Landing,
    /// At toe-off: the push-off's answer (jump height from take-off velocity, toe-off
    /// posture, GRF) in a tenth of the time; the flight's values are null. The page draws it
    /// first, then asks for the landing.
    ToeOff,
}

/// A request's scene: the served one with the request's changes applied.
struct Prepared<'a> {
    served: &'a ServedScene,
    until: Until,
    overrides: Vec<Override>,
    scene: Scene,
}

/// What `POST /api/*` answers with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Product {
    Run,
    Json,
    Csv,
    Scene,
    Search(JobKind),
}

/// The server's state: the scenes, their controls, the limits and the address requests must
/// name.
pub struct Api {
    catalogue: Catalogue,
    limits: Limits,
    port: u16,
    scenes_json: serde_json::Value,
    /// Per served scene, the `--set` paths of its inputs (what a search reports back).
    search_paths: std::collections::HashMap<String, Vec<String>>,
    jobs: Jobs,
}

impl Api {
    /// The API over these scenes, for a server on 127.0.0.1:`port`.
    pub fn new(catalogue: Catalogue, limits: Limits, port: u16) -> Api {
        let all: Vec<_> = catalogue.scenes.iter().map(controls).collect();
        // What a search reports back: each scene's `--set` paths among its inputs.
        let search_paths = all
            .iter()
            .map(|c| {
                let inputs = c.groups.iter().flat_map(|g| &g.inputs);
                let paths = inputs.filter(|i| i.path != "load" && i.path != "dt");
                (c.name.clone(), paths.map(|i| i.path.clone()).collect())
            })
            .collect();
        let scenes_json = serde_json::json!({
            "default": catalogue.default,
            "scenes": all,
            "limits": {
                "max_body_bytes": limits.max_body_bytes,
                "max_steps": limits.max_steps,
            },
        });
        Api {
            catalogue,
            limits,
            port,
            scenes_json,
            search_paths,
            jobs: Jobs::default(),
        }
    }

    /// The limits requests are held to.
    pub fn limits(&self) -> Limits {
        self.limits
    }

    /// Whether a `Host` header names this server on loopback (a page loaded from another
    /// name that resolves here, DNS rebinding, is refused).
    fn host_ok(&self, host: Option<&str>) -> bool {
        let port = self.port.to_string();
        host.is_some_and(|h| {
            ["127.0.0.1", "localhost"]
                .iter()
                .any(|name| h.eq_ignore_ascii_case(&format!("{name}:{port}")))
        })
    }

    /// Whether an `Origin` header (if any) is this server's own page.
    fn origin_ok(&self, origin: Option<&str>) -> bool {
        origin.is_none_or(|o| {
            ["127.0.0.1", "localhost"]
                .iter()
                .any(|name| o.eq_ignore_ascii_case(&format!("http://{name}:{}", self.port)))
        })
    }

    /// The answer to a request.
    pub fn handle(&self, req: &Request<'_>) -> Response {
        if !self.host_ok(req.host) {
            return Response::error(
                403,
                format!(
                    "the Host header must be 127.0.0.1:{0} or localhost:{0} (got {1})",
                    self.port,
                    req.host.unwrap_or("none")
                ),
            );
        }
        if !self.origin_ok(req.origin) {
            return Response::error(
                403,
                format!(
                    "requests from another page are refused (Origin {})",
                    req.origin.unwrap_or("")
                ),
            );
        }
        let path = req.url.split(['?', '#']).next().unwrap_or("");
        let product = match path {
            "/api/run" => Some(Product::Run),
            "/api/json" => Some(Product::Json),
            "/api/csv" => Some(Product::Csv),
            "/api/scene" => Some(Product::Scene),
            "/api/match" => Some(Product::Search(JobKind::Match)),
            "/api/optimize" => Some(Product::Search(JobKind::Optimize)),
            _ => None,
        };
        match (req.method, path, product) {
            ("GET" | "HEAD", "/" | "/index.html", _) => {
                Response::ok("text/html; charset=utf-8", INDEX_HTML)
            }
            ("GET" | "HEAD", "/page.js", _) => {
                Response::ok("text/javascript; charset=utf-8", PAGE_JS)
            }
            ("GET" | "HEAD", "/page.css", _) => Response::ok("text/css; charset=utf-8", PAGE_CSS),
            ("GET" | "HEAD", "/api/scenes", _) => Response::json(&self.scenes_json),
            ("GET" | "HEAD", "/api/job", _) => Response::json(&self.jobs.status()),
            ("POST", "/api/job/cancel", _) => {
                Response::json(&serde_json::json!({ "cancelled": self.jobs.cancel() }))
            }
            ("POST", _, Some(p)) => self.post(p, req.body),
            (
                _,
                "/" | "/index.html" | "/page.js" | "/page.css" | "/api/scenes" | "/api/job"
                | "/api/job/cancel",
                _,
            )
            | (_, _, Some(_)) => {
                Response::error(405, format!("{} is not allowed on {path}", req.method))
            }
            _ => Response::error(404, format!("nothing is served at {path}")),
        }
    }

    fn post(&self, product: Product, body: &[u8]) -> Response {
        let request: RunRequest = match serde_json::from_slice(body) {
            Ok(r) => r,
            Err(e) => {
                return Response::error(400, format!("the request body is not a run request: {e}"))
            }
        };
        let is_search = matches!(product, Product::Search(_));
        if request.budget.is_some() && !is_search {
            return Response::error(400, "budget applies to /api/match and /api/optimize only");
        }
        let prepared = match self.prepare(&request) {
            Ok(p) => p,
            Err(e) => return Response::error(400, e),
        };
        match product {
            Product::Search(kind) => self.start_search(kind, &prepared, request.budget),
            Product::Scene => match scene::to_ron(&prepared.scene) {
                Ok(text) => Response {
                    filename: Some(file_name(&prepared.served.name, "ron")),
                    ..Response::ok("text/plain; charset=utf-8", text)
                },
                Err(e) => Response::error(500, e),
            },
            _ => self.run(product, &prepared),
        }
    }

    /// Starts a search of the prepared scene: 202 with its job number.
    fn start_search(&self, kind: JobKind, p: &Prepared<'_>, budget: Option<usize>) -> Response {
        let paths = self
            .search_paths
            .get(&p.served.name)
            .cloned()
            .unwrap_or_default();
        let budget = budget.unwrap_or(DEFAULT_BUDGET);
        match self
            .jobs
            .start(kind, &p.served.name, p.scene.clone(), budget, paths)
        {
            Ok(v) => Response {
                status: 202,
                ..Response::json(&v)
            },
            Err((status, message)) => Response::error(status, message),
        }
    }

    /// The served scene with the request's changes: refused when it names a file, would
    /// take too many steps, or is not a valid scene (in the CLI's words).
    fn prepare(&self, r: &RunRequest) -> Result<Prepared<'_>, String> {
        let name = r.scene.as_deref().unwrap_or(&self.catalogue.default);
        let served = self.catalogue.get(name).ok_or_else(|| {
            format!(
                "no served scene `{name}`; the scenes are: {}",
                self.catalogue.names().join(", ")
            )
        })?;
        if r.set.len() > self.limits.max_sets {
            return Err(format!(
                "{} changes in one request; the limit is {}",
                r.set.len(),
                self.limits.max_sets
            ));
        }
        let mut overrides = Vec::new();
        overrides.extend(r.dt.map(Override::Dt));
        overrides.extend(r.model.map(Override::Model));
        overrides.extend(r.load.map(Override::Load));
        overrides.extend(r.contact.clone().map(Override::Contact));
        for expr in &r.set {
            let path = expr.split('=').next().unwrap_or("").trim();
            if path == "measured_grf" || path.starts_with("measured_grf.") {
                return Err(format!(
                    "override `--set {expr}`: the server reads no files, and `measured_grf` names one"
                ));
            }
            overrides.push(Override::Set(expr.clone()));
        }
        let scene = scene::apply_overrides(&served.scene, &overrides).map_err(|e| e.to_string())?;
        if scene.measured_grf != served.scene.measured_grf {
            return Err("the server reads no files: the changes name a measured GRF file".into());
        }
        let steps = scene.integration.end_s / scene.integration.dt_s;
        // Validation keeps dt positive and finite, so the count is a number.
        if steps.is_nan() || steps > self.limits.max_steps as f64 {
            return Err(format!(
                "the run would take {steps:.0} steps (integration.end_s / dt); the server's limit is {} a request",
                self.limits.max_steps
            ));
        }
        Ok(Prepared {
            served,
            until: r.until,
            overrides,
            scene,
        })
    }

    /// The rollout of a prepared scene, answered as `product`.
    fn run(&self, product: Product, p: &Prepared<'_>) -> Response {
        let model = match Model::try_build(&p.scene) {
            Ok(m) => m,
            Err(e) => return Response::error(400, e),
        };
        let options = match p.until {
            Until::Landing => RolloutOptions::landing(),
            Until::ToeOff => RolloutOptions::jump(StopAt::ToeOff),
        };
        let result = if product == Product::Run {
            rollout::simulate_with_poses(&model, options)
        } else {
            rollout::simulate(&model, options)
        };
        let measured = p.served.measured_grf.as_ref();
        let summary = analysis::summarize_against(&result, measured, p.scene.measurement.as_ref());
        match product {
            Product::Csv => match output::record_csv(&result.record) {
                Ok(csv) => Response {
                    filename: Some(file_name(&p.served.name, "csv")),
                    ..Response::ok("text/csv; charset=utf-8", csv)
                },
                Err(e) => Response::error(500, e),
            },
            Product::Json => match serde_json::to_value(&summary) {
                Ok(v) => Response {
                    filename: Some(file_name(&p.served.name, "json")),
                    ..Response::json(&v)
                },
                Err(e) => Response::error(500, Error::internal(format!("JSON: {e}"))),
            },
            _ => self.run_answer(p, &summary, &result),
        }
    }

    /// `POST /api/run`'s object: `run --json`'s, plus the record, the stick figure, the
    /// summary's rows beside the measured values, and the measured GRF.
    fn run_answer(
        &self,
        p: &Prepared<'_>,
        summary: &analysis::RunSummary,
        result: &rollout::RolloutResult,
    ) -> Response {
        let condition = output::Condition::new(&p.served.scene, &p.overrides, &p.scene);
        let rows: Vec<serde_json::Value> =
            output::summary_rows(&p.scene, summary, &analysis::extras(result))
                .into_iter()
                .map(|(label, simulated, measured, decimals, unit)| {
                    serde_json::json!({
                        "label": label, "simulated": simulated, "measured": measured,
                        "decimals": decimals, "unit": unit,
                    })
                })
                .collect();
        let record: Vec<Vec<Option<f64>>> = result
            .record
            .iter()
            .map(|s| output::csv_values(s).to_vec())
            .collect();
        let Ok(serde_json::Value::Object(mut answer)) = serde_json::to_value(summary) else {
            return Response::error(500, Error::internal("the run summary is not a JSON object"));
        };
        let extra = serde_json::json!({
            "record": { "columns": output::CSV_COLUMNS, "rows": record },
            "figure": output::figure::figure("simulated", &p.scene, result),
            "summary_rows": rows,
            "title": condition.title(&p.scene.name),
            "measured_label": condition.measured_label(),
            "measured_grf": p.served.measured_grf,
            "scene": p.served.name,
            "overrides": p.overrides.iter().map(|o| o.to_string()).collect::<Vec<_>>(),
            "until": match p.until { Until::Landing => "landing", Until::ToeOff => "toe-off" },
        });
        if let serde_json::Value::Object(m) = extra {
            answer.extend(m);
        }
        Response::json(&serde_json::Value::Object(answer))
    }
}

/// A download's file name: the scene's name with `/` as `_`, and the extension.
fn file_name(scene: &str, ext: &str) -> String {
    format!(
        "{}.{ext}",
        output::safe_name(scene.trim_end_matches(".ron"))
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn api() -> Api {
        Api::new(Catalogue::load(None).unwrap(), Limits::default(), 8080)
    }

    fn post(api: &Api, path: &str, body: &str) -> Response {
        api.handle(&Request {
            method: "POST",
            url: path,
            host: Some("127.0.0.1:8080"),
            origin: Some("http://127.0.0.1:8080"),
            body: body.as_bytes(),
        })
    }

    fn text(r: &Response) -> String {
        String::from_utf8_lossy(&r.body).into_owned()
    }

    #[test]
    fn hosts_and_origins_other_than_loopback_are_refused() {
        let a = api();
        let get = |host, origin| {
            a.handle(&Request {
                method: "GET",
                url: "/",
                host,
                origin,
                body: b"",
            })
            .status
        };
        assert_eq!(get(Some("127.0.0.1:8080"), None), 200);
        assert_eq!(
            get(Some("localhost:8080"), Some("http://localhost:8080")),
            200
        );
        assert_eq!(get(Some("evil.example:8080"), None), 403);
        assert_eq!(get(Some("127.0.0.1:9999"), None), 403);
        assert_eq!(get(None, None), 403);
        assert_eq!(
            get(Some("127.0.0.1:8080"), Some("http://evil.example")),
            403
        );
    }

    #[test]
    fn routes_answer_with_their_status() {
        let a = api();
        let req = |method, url| {
            a.handle(&Request {
                method,
                url,
                host: Some("localhost:8080"),
                origin: None,
                body: b"{}",
            })
            .status
        };
        assert_eq!(req("GET", "/page.js"), 200);
        assert_eq!(req("GET", "/api/scenes"), 200);
        assert_eq!(req("GET", "/etc/passwd"), 404);
        assert_eq!(req("GET", "/api/run"), 405);
        assert_eq!(req("DELETE", "/"), 405);
    }

    #[test]
    fn files_are_never_named_by_a_request() {
        let a = api();
        let r = post(
            &a,
            "/api/run",
            r#"{"set": ["measured_grf=Some(\"/etc/passwd\")"]}"#,
        );
        assert_eq!(r.status, 400);
        assert!(text(&r).contains("reads no files"), "{}", text(&r));
        let r = post(
            &a,
            "/api/run",
            r#"{"set": ["subject=File(\"/etc/passwd\")"]}"#,
        );
        assert_eq!(r.status, 400);
        assert!(!text(&r).contains("root:"), "{}", text(&r));
        let r = post(&a, "/api/run", r#"{"scene": "/etc/passwd"}"#);
        assert_eq!(r.status, 400);
        assert!(text(&r).contains("no served scene"), "{}", text(&r));
    }

    #[test]
    fn bad_requests_get_the_cli_s_words() {
        let a = api();
        let r = post(&a, "/api/run", "{not json");
        assert_eq!(r.status, 400);
        assert!(text(&r).starts_with("error: the request body is not a run request"));
        let r = post(&a, "/api/run", r#"{"sets": []}"#);
        assert_eq!(r.status, 400);
        assert!(text(&r).contains("unknown field `sets`"), "{}", text(&r));
        let r = post(
            &a,
            "/api/run",
            r#"{"set": ["activation.timing.hip.ramp_s=-1.0"]}"#,
        );
        assert_eq!(r.status, 400);
        assert!(
            text(&r).contains("--set activation.timing.hip.ramp_s=-1.0"),
            "{}",
            text(&r)
        );
        let r = post(&a, "/api/run", r#"{"dt": 0.00001}"#);
        assert_eq!(r.status, 400);
        assert!(
            text(&r).contains("the server's limit is 25000"),
            "{}",
            text(&r)
        );
    }

    #[test]
    fn a_scene_download_loads_back_to_the_same_scene() {
        let a = api();
        let body = r#"{"scene": "athlete/sj_25kg", "set": ["activation.timing.knee.onset_s=0.03"], "load": 30}"#;
        let r = post(&a, "/api/scene", body);
        assert_eq!(r.status, 200, "{}", text(&r));
        assert_eq!(r.filename.as_deref(), Some("athlete_sj_25kg.ron"));
        let back = scene::parse_scene(std::path::Path::new("x.ron"), &text(&r), &[]).unwrap();
        let served = a.catalogue.get("athlete/sj_25kg").unwrap();
        let expected = scene::apply_overrides(
            &served.scene,
            &[
                Override::Load(30.0),
                Override::Set("activation.timing.knee.onset_s=0.03".into()),
            ],
        )
        .unwrap();
        assert_eq!(
            scene::to_ron(&back).unwrap(),
            scene::to_ron(&expected).unwrap()
        );
    }
}
