// Checks Kubernetes manifests against the API's OpenAPI schemas, on the client side:
// no cluster is needed. The schemas and their validators are those the npm package
// kubernetes-models ships (one model per kind, with validate()).
//
//   kubectl kustomize docker/k8s | node tests/container/k8s/validate.mjs
//   node tests/container/k8s/validate.mjs FILE.yaml...
//
// Prints one line per document ("ok Deployment/gearrattle-server", or the schema's
// complaints) and exits 1 if any document is invalid, of a kind it cannot check, or if
// there is no document at all.
import { readFileSync } from "node:fs";
import { parseAllDocuments } from "yaml";

function sources() {
  const files = process.argv.slice(2);
  if (files.length === 0) return [["<stdin>", readFileSync(0, "utf8")]];
  return files.map((file) => [file, readFileSync(file, "utf8")]);
}

async function modelOf(apiVersion, kind) {
  // apps/v1 -> kubernetes-models/apps/v1/Deployment; the core group's v1 -> v1/Service.
  if (!/^[a-z0-9.]+(\/[a-z0-9]+)?$/.test(apiVersion) || !/^[A-Za-z]+$/.test(kind)) return null;
  try {
    return (await import(`kubernetes-models/${apiVersion}/${kind}`))[kind];
  } catch {
    return null;
  }
}

let documents = 0;
let failures = 0;
for (const [source, text] of sources()) {
  for (const document of parseAllDocuments(text)) {
    const manifest = document.toJS();
    if (manifest === null) continue;
    documents += 1;
    const label = `${manifest.kind}/${manifest.metadata?.name} (${source})`;
    const Model = await modelOf(manifest.apiVersion ?? "", manifest.kind ?? "");
    if (Model === undefined || Model === null) {
      console.log(`unknown kind ${manifest.apiVersion} ${manifest.kind}: ${label}`);
      failures += 1;
      continue;
    }
    try {
      new Model(manifest).validate();
      console.log(`ok ${label}`);
    } catch (error) {
      console.log(`invalid ${label}: ${error.message}`);
      failures += 1;
    }
  }
}
if (documents === 0) {
  console.log("no manifest to check");
  failures += 1;
}
process.exitCode = failures === 0 ? 0 : 1;
