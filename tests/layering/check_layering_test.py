#!/usr/bin/env python3
"""scripts/check-layering on small trees made here: a wrong arrow fails the
check, naming the file, the line and the rule; the allowed arrows and an
`allow` exception pass."""
import os
import subprocess
import sys
import tempfile
import unittest

CHECK = sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(
    os.path.dirname(__file__), "..", "..", "scripts", "check-layering")
RULES = os.path.join(os.path.dirname(os.path.abspath(CHECK)), "layering.rules")


def tree(files):
    root = tempfile.mkdtemp(prefix="layering-")
    for path, text in files.items():
        full = os.path.join(root, path)
        os.makedirs(os.path.dirname(full), exist_ok=True)
        with open(full, "w") as f:
            f.write(text)
    return root


def check(root):
    return subprocess.run([sys.executable, CHECK, "--rules", RULES, root],
                          capture_output=True, text=True)


class CheckLayeringTest(unittest.TestCase):
    def test_allowed_arrows_pass(self):
        root = tree({
            "sim/a.cc": '#include "sim/a.h"\n#include "util/format.h"\n',
            "wire/b.cc": '#include "sim/sweep/sample.h"\n#include "proto/tapsim/v1/sweep.pb.h"\n',
            "server/store/c.cc": '#include "sim/sweep/sample.h"\n',
            "server/host/d.cc": '#include "worker/worker.h"\n#include "web/web_assets.h"\n',
            "client/e.cc": '#include "server/host/server.h"\n#include "report/plot.h"\n',
        })
        r = check(root)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)

    def test_worker_including_the_server_fails(self):
        root = tree({"worker/worker.cc": '// x\n#include "server/service_core.h"\n'})
        r = check(root)
        self.assertEqual(r.returncode, 1)
        self.assertIn("worker/worker.cc:2: worker/worker.cc may not include "
                      "server/service_core.h", r.stdout)

    def test_each_forbidden_arrow_of_the_issue_fails(self):
        for source, header in [("sim/x.cc", "proto/tapsim/v1/sweep.pb.h"),
                               ("sim/x.cc", "wire/json.h"),
                               ("sim/x.cc", "report/plot.h"),
                               ("client/x.cc", "server/service_core.h"),
                               ("client/x.cc", "server/store/sqlite_store.h"),
                               ("client/x.cc", "server/http/rest_server.h"),
                               ("server/store/x.cc", "sim/models/tapping_model.h"),
                               ("report/x.cc", "server/api.h"),
                               ("report/x.cc", "client/rpc.h"),
                               ("server/http/x.cc", "worker/worker.h")]:
            with self.subTest(source=source, header=header):
                r = check(tree({source: f'#include "{header}"\n'}))
                self.assertEqual(r.returncode, 1, r.stdout)
                self.assertIn(f"may not include {header}", r.stdout)

    def test_the_core_may_not_include_its_faces(self):
        r = check(tree({"server/api.cc": '#include "server/grpc/tapsim_service.h"\n'}))
        self.assertEqual(r.returncode, 1, r.stdout)

    def test_bad_rules_are_refused(self):
        root = tree({"rules": "deny sim/\n"})
        r = subprocess.run([sys.executable, CHECK, "--rules", os.path.join(root, "rules"), root],
                           capture_output=True, text=True)
        self.assertNotEqual(r.returncode, 0)
        self.assertNotEqual(r.returncode, 1)


if __name__ == "__main__":
    unittest.main()
