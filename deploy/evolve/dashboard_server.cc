#include "deploy/evolve/dashboard_server.h"

#include <httplib.h>

#include "deploy/evolve/run_monitor.h"

namespace evolve::cli {
namespace {

// Plain HTML, CSS and a canvas plot: no library to fetch (a cluster's browser may have no
// internet), nothing from the network written as markup.
constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>EVOLVE monitor</title>
<style>
body{font-family:sans-serif;margin:16px;background:#fafafa;color:#222}
h1{font-size:20px;margin:0 0 8px} h2{font-size:16px;margin:18px 0 6px}
table{border-collapse:collapse;font-size:13px} td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}
th{background:#eee} .silent{color:#b00;font-weight:bold}
.curves{display:flex;gap:12px;flex-wrap:wrap} canvas{background:#fff;border:1px solid #ccc}
.frames{display:flex;gap:12px;flex-wrap:wrap} figure{margin:0;font-size:12px;text-align:center}
figure img{width:192px;height:192px;image-rendering:pixelated;border:1px solid #ccc;display:block}
#meta{font-size:13px;color:#555}
</style></head><body>
<h1>EVOLVE monitor</h1><div id="meta"></div><div id="runs"></div>
<script>
const INITIAL = __STATE__;
let updates = 0;
function el(tag, text, cls) { const e = document.createElement(tag); if (text !== undefined) e.textContent = text; if (cls) e.className = cls; return e; }
function plot(title, xs, ys, color) {
  const c = document.createElement('canvas'); c.width = 320; c.height = 180; c.dataset.title = title; c.dataset.points = ys.length;
  const g = c.getContext('2d'); g.font = '12px sans-serif'; g.fillStyle = '#222'; g.fillText(title, 8, 14);
  if (ys.length === 0) { g.fillText('no iteration finished yet', 90, 95); return c; }
  const L = 44, R = 10, T = 24, B = 26, W = c.width - L - R, H = c.height - T - B;
  let lo = Math.min(...ys), hi = Math.max(...ys); if (hi - lo < 1e-9) { hi += 0.5; lo -= 0.5; }
  const x0 = Math.min(...xs), x1 = Math.max(...xs, x0 + 1);
  const X = x => L + (x - x0) / (x1 - x0) * W, Y = y => T + H - (y - lo) / (hi - lo) * H;
  g.strokeStyle = '#999'; g.strokeRect(L, T, W, H);
  g.fillStyle = '#555'; g.fillText(hi.toPrecision(3), 2, T + 8); g.fillText(lo.toPrecision(3), 2, T + H);
  g.fillText('iteration ' + x0, L, c.height - 8); g.fillText(String(x1), L + W - 14, c.height - 8);
  g.strokeStyle = color; g.lineWidth = 2; g.beginPath();
  xs.forEach((x, i) => { i ? g.lineTo(X(x), Y(ys[i])) : g.moveTo(X(x), Y(ys[i])); }); g.stroke();
  g.fillStyle = color; xs.forEach((x, i) => { g.beginPath(); g.arc(X(x), Y(ys[i]), 3, 0, 7); g.fill(); });
  return c;
}
function draw(state) {
  updates += 1; document.body.dataset.updates = updates;
  const root = document.getElementById('runs'); root.replaceChildren();
  const runs = Object.entries(state.runs || {});
  document.getElementById('meta').textContent = runs.length ? runs.length + ' run(s), updated ' + new Date().toLocaleTimeString() : 'no run heard yet';
  for (const [id, r] of runs) {
    const sec = el('section'); sec.className = 'run'; sec.dataset.run = id;
    sec.append(el('h2', 'run ' + id + (r.done ? ' (done)' : '')));
    sec.append(el('div', 'iteration ' + r.iteration + ' · stage ' + r.stage + ' · horizon ' + r.horizon +
                   ' · weight version ' + r.weight_version + ' · rollouts ' + r.rollouts_accepted +
                   ' · recent mean reward ' + r.mean_reward.toFixed(3), 'summary'));
    const t = el('table'); t.className = 'processes';
    const hr = el('tr'); ['process', 'role', 'host', 'state', 'version', 'throughput', 'heartbeat age'].forEach(h => hr.append(el('th', h))); t.append(hr);
    for (const p of r.processes) {
      const tr = el('tr'); tr.dataset.role = p.role; if (p.silent) tr.className = 'silent';
      [p.sender, p.role, p.host, p.state + (p.silent ? ' (silent)' : ''), String(p.weight_version),
       p.rate.toFixed(2) + ' ' + p.rate_counter + '/s', p.last_heartbeat_age_s.toFixed(1) + ' s'].forEach(v => tr.append(el('td', v)));
      t.append(tr);
    }
    sec.append(t);
    const h = r.history || [], xs = h.map(p => p.iteration);
    const curves = el('div'); curves.className = 'curves';
    curves.append(plot('mean reward', xs, h.map(p => p.mean_reward), '#1565c0'),
                  plot('critic calls', xs, h.map(p => p.critic_calls), '#2e7d32'),
                  plot('rollouts/s', xs, h.map(p => p.rollouts_per_s), '#c62828'));
    sec.append(el('h2', 'per iteration')); sec.append(curves);
    const frames = el('div'); frames.className = 'frames';
    for (const f of r.frames || []) {
      const fig = el('figure'); const img = el('img');
      img.alt = f.sender; img.onload = () => { img.dataset.loaded = img.naturalWidth; };
      img.src = '/frame?run=' + encodeURIComponent(id) + '&sender=' + encodeURIComponent(f.sender) + '&t=' + updates;
      fig.append(img, el('figcaption', f.sender + ' · ' + f.suite + ' task ' + f.task + ' · step ' + f.step +
                                        (f.progress >= 0 ? ' · progress ' + f.progress.toFixed(2) : '')));
      frames.append(fig);
    }
    if ((r.frames || []).length) { sec.append(el('h2', 'cameras')); sec.append(frames); }
    root.append(sec);
  }
}
draw(INITIAL);
setInterval(() => fetch('/api/state').then(r => r.json()).then(draw).catch(() => {}), 1000);
</script></body></html>
)HTML";

}  // namespace

std::string DashboardPage(const std::string& state_json) {
  std::string page = kPage;
  // JSON inside a <script>: "</" would end it early, so it is written "<\/".
  std::string safe;
  for (size_t i = 0; i < state_json.size(); ++i) {
    if (state_json[i] == '<' && i + 1 < state_json.size() && state_json[i + 1] == '/') safe += "<\\";
    else safe += state_json[i];
  }
  page.replace(page.find("__STATE__"), 9, safe);
  return page;
}

DashboardServer::DashboardServer(const RunMonitor* monitor) : monitor_(monitor), server_(std::make_unique<httplib::Server>()) {
  server_->Get("/", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(DashboardPage(monitor_->Snapshot().dump()), "text/html; charset=utf-8");
  });
  server_->Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    res.set_content(monitor_->Snapshot().dump(), "application/json");
  });
  server_->Get("/frame", [this](const httplib::Request& req, httplib::Response& res) {
    std::string jpeg;
    if (!monitor_->Frame(req.get_param_value("run"), req.get_param_value("sender"), &jpeg)) {
      res.status = 404;
      res.set_content("no frame from that actor", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_content(jpeg, "image/jpeg");
  });
}

DashboardServer::~DashboardServer() { Stop(); }

std::string DashboardServer::Start(const std::string& address, int port) {
  if (!server_->bind_to_port(address.c_str(), port))
    return "cannot listen on " + address + ":" + std::to_string(port) + " (in use, or not an address of this host)";
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  return "";
}

void DashboardServer::Stop() {
  if (server_) server_->stop();
  if (thread_.joinable()) thread_.join();
}

}  // namespace evolve::cli
