// The studio's HTTP API: JSON in, JSON or GLB out. Errors carry the server's message.
export class ApiError extends Error {
  constructor(status, message) { super(message); this.status = status; }
}

async function check(res) {
  if (res.ok) return res;
  let message = res.statusText;
  try { message = (await res.json()).error || message; } catch { /* not JSON */ }
  throw new ApiError(res.status, message);
}

export async function getJson(path) { return (await check(await fetch(path))).json(); }

export async function postJson(path, body, opts = {}) {
  const res = await check(await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' },
                                              body: JSON.stringify(body), signal: opts.signal }));
  return res.json();
}

/// A GLB and the counts the server sent with it.
export async function postGlb(path, body, opts = {}) {
  const res = await check(await fetch(path, { method: 'POST', headers: { 'Content-Type': 'application/json' },
                                              body: JSON.stringify(body), signal: opts.signal }));
  const info = {};
  for (const [k, v] of res.headers) if (k.startsWith('x-anthesis-')) info[k.slice(11)] = v;
  return { bytes: await res.arrayBuffer(), info };
}

export function base64ToBuffer(text) {
  const bin = atob(text);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; ++i) out[i] = bin.charCodeAt(i);
  return out.buffer;
}

/// Starts a browser download of a file of a data folder.
export function download(path) {
  const a = document.createElement('a');
  a.href = '/api/files/raw?path=' + encodeURIComponent(path);
  a.download = path.split('/').pop();
  document.body.appendChild(a);
  a.click();
  a.remove();
}

/// Follows a job's server-sent events until it ends; resolves with its last state.
export function followJob(id, onState) {
  return new Promise((resolve) => {
    const events = new EventSource(`/api/jobs/${id}/events`);
    events.onmessage = (e) => {
      const s = JSON.parse(e.data);
      onState(s);
      if (s.state !== 'running') { events.close(); resolve(s); }
    };
    events.onerror = async () => {
      events.close();
      try { resolve(await getJson(`/api/jobs/${id}`)); } catch (err) { resolve({ state: 'failed', message: String(err) }); }
    };
  });
}
