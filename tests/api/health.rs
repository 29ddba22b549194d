//! The OpenAPI document, health, metrics and the dashboard.

use crate::support::*;

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_served_openapi_is_the_checked_in_one_and_lists_every_route() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, served) = app.get("/api/v1/openapi.json").await;
    assert_eq!(s, 200);
    let file: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json"))
            .unwrap(),
    )
    .unwrap();
    assert_eq!(served, file);
    assert_eq!(file["openapi"], "3.1.0");
    let paths = file["paths"].as_object().unwrap();
    for (method, path) in shipevac::service::api::ROUTES {
        let op = &paths
            .get(*path)
            .unwrap_or_else(|| panic!("{path} missing from openapi.json"))[method.to_lowercase()];
        assert!(op.is_object(), "{method} {path} missing from openapi.json");
    }
    // And every documented operation is routed (not the fallback, not 405).
    for (path, ops) in paths {
        for method in ops.as_object().unwrap().keys() {
            let url = app.url(&path.replace("{id}", "x"));
            let m = reqwest::Method::from_bytes(method.to_uppercase().as_bytes()).unwrap();
            let r = app.client.request(m, url).body("{}").send().await.unwrap();
            assert_ne!(r.status().as_u16(), 405, "{method} {path}");
            if r.headers()["content-type"]
                .to_str()
                .unwrap()
                .starts_with("application/json")
            {
                let b: Value = r.json().await.unwrap();
                assert_ne!(b["error"], "no_route", "{method} {path}");
            }
        }
    }
    assert_eq!(
        ROUTES_COUNT,
        paths
            .values()
            .map(|o| o.as_object().unwrap().len())
            .sum::<usize>()
    );
    // The history: its parameters are the documented ones, and a served page and its
    // entries have every required key and no undocumented one.
    let get = &paths["/api/v1/scenarios"]["get"];
    let names: Vec<&str> = get["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["limit", "before", "ship", "status"]);
    assert_eq!(get["parameters"][0]["schema"]["maximum"], 200);
    assert_eq!(get["parameters"][0]["schema"]["default"], 50);
    let schemas = &file["components"]["schemas"];
    let keys_match = |value: &Value, schema: &Value, what: &str| {
        let props = schema["properties"].as_object().unwrap();
        for k in schema["required"].as_array().unwrap() {
            assert!(
                value.get(k.as_str().unwrap()).is_some(),
                "{what} lacks {k}: {value}"
            );
        }
        for k in value.as_object().unwrap().keys() {
            assert!(props.contains_key(k), "{what} has undocumented {k}");
        }
    };
    app.submit(&tiny(1)).await;
    let (_, page) = app.get("/api/v1/scenarios?limit=1").await;
    keys_match(&page, &schemas["HistoryPage"], "HistoryPage");
    keys_match(&page["items"][0], &schemas["HistoryEntry"], "HistoryEntry");
    app.stop().await;
}

const ROUTES_COUNT: usize = shipevac::service::api::ROUTES.len();

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_metrics_and_the_dashboard_are_served() {
    let app = spawn_with(Opts {
        workers: 0,
        ..Opts::default()
    })
    .await;
    let (s, h) = app.get("/api/v1/health").await;
    assert_eq!((s, h["status"].as_str()), (200, Some("ok")));
    app.submit(&tiny(1)).await;
    let m = app
        .client
        .get(app.url("/metrics"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(m.contains("shipevac_queue_length 1"), "{m}");
    assert!(m.contains("# TYPE shipevac_job_run_seconds histogram"));
    let page = app
        .client
        .get(app.url("/"))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(page.contains("/api/v1/openapi.json"));
    app.stop().await;
}
