"""A keystore made by SROS2's own code, without ROS: a check that omniservo reads what
`ros2 security create_keystore` and `create_enclave` write (docs/ros2.md, "Securing the robot").

    python3 scripts/sros2-keystore.py SROS2_CHECKOUT KEYSTORE ENCLAVE [ENCLAVE ...]

SROS2_CHECKOUT is a clone of https://github.com/ros2/sros2 (tested: 0.13.0, e349fcf); its
Python needs `cryptography` (< 42: SROS2 passes the curve's class, which later releases
refuse) and `lxml`. ROS_DOMAIN_ID sets the governance's and permissions' domain, as in ROS.
The four ROS names SROS2 imports come from interop/sros2_shim/.
"""

import os
import pathlib
import sys

here = pathlib.Path(__file__).resolve().parent
checkout, keystore, enclaves = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2]), sys.argv[3:]
os.environ["SROS2_SHARE"] = str(checkout / "sros2")
sys.path[:0] = [str(checkout / "sros2"), str(here.parent / "interop" / "sros2_shim")]

from sros2.keystore import create_enclave, create_keystore  # noqa: E402

if not enclaves:
    sys.exit("usage: sros2-keystore.py SROS2_CHECKOUT KEYSTORE ENCLAVE [ENCLAVE ...]")
create_keystore(keystore)
for name in enclaves:
    create_enclave(keystore, name)
print(f"{keystore}: SROS2's keystore, enclaves {' '.join(enclaves)}")
