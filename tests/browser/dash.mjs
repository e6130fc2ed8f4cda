// Opens the live dashboard in headless Chromium and checks what a person would look for:
// the process list, an episode count that rises on the learning curve, the world drawn, a
// skill in the tree with its initiation set, a service answer, and the undecodable messages
// counted on the status line; a second page opened later gets the whole state at once (what
// a browser that reconnects gets). Writes a screenshot of each view into OUTDIR and prints
// one JSON line of what it saw.
//
//     node dash.mjs URL OUTDIR
import { chromium } from "playwright-core";

const [url, out] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const seen = {};
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const errors = [];
  page.on("pageerror", e => errors.push(String(e)));
  await page.goto(url);
  const wait = (sel, ms = 60000) => page.waitForSelector(sel, { timeout: ms, state: "attached" });
  await wait("#status[data-state=live]");
  await wait('#processes tbody tr[data-role="sim"]');
  seen.processes = await page.$$eval("#processes tbody tr[data-role]", rows =>
    rows.map(r => r.dataset.role + "/" + r.dataset.instance));
  seen.serves = await page.$eval('#processes tbody tr[data-role="sim"] td:last-child', td => td.textContent);
  await page.waitForFunction(() => Number(document.querySelector("#learning").dataset.episodes) >= 1,
                             null, { timeout: 120000 });
  const first = Number(await page.$eval("#learning", s => s.dataset.episodes));
  await page.waitForFunction(n => Number(document.querySelector("#learning").dataset.episodes) > n,
                             first, { timeout: 120000 });
  seen.episodes = [first, Number(await page.$eval("#learning", s => s.dataset.episodes))];
  await wait('#world figure[data-env="pinball"]');
  await page.waitForFunction(() => /episode \d+, step \d+/.test(
    document.querySelector('#world figure[data-env="pinball"] figcaption').textContent), null, { timeout: 60000 });
  seen.world = await page.$eval('#world figure[data-env="pinball"] figcaption', f => f.textContent);
  await wait("#skills li[data-skill]");
  await page.click("#skills li[data-skill] > span");
  await wait("#skills .detail canvas[data-heatmap=drawn]");
  seen.skills = await page.$$eval("#skills li[data-skill]", l => l.map(x => x.dataset.skill));
  // The deepest skill's chain of parents, as the tree nests it.
  await wait('#skills li[data-skill="demo-root"] li[data-skill="demo-child"] li[data-skill="demo-grandchild"]');
  seen.tree = await page.$eval('#skills li[data-skill="demo-grandchild"]', li => {
    const chain = [];
    for (let e = li; e; e = e.parentElement.closest("li[data-skill]")) chain.unshift(e.dataset.skill);
    return chain.join(">");
  });
  await wait("#services li[data-service]");
  seen.services = await page.$$eval("#services li[data-service] div:nth-child(2)", l => l.map(x => x.textContent));
  await page.waitForFunction(() => Number(document.querySelector("#status").dataset.bad) > 0, null,
                             { timeout: 60000 });
  seen.status = await page.$eval("#status", s => s.textContent);
  for (const view of ["processes", "learning", "world", "skills", "services"]) {
    await page.locator("#" + view).screenshot({ path: `${out}/dash-${view}.png` });
  }
  await page.screenshot({ path: `${out}/dash.png`, fullPage: true });

  // A page that comes later (or back) gets everything at once, from the snapshot.
  const again = await browser.newPage();
  await again.goto(url);
  await again.waitForSelector("#skills li[data-skill]", { timeout: 10000, state: "attached" });
  seen.again = {
    episodes: Number(await again.$eval("#learning", s => s.dataset.episodes)),
    skills: await again.$$eval("#skills li[data-skill]", l => l.length),
  };
  seen.errors = errors;
} finally {
  await browser.close();
}
console.log(JSON.stringify(seen));
