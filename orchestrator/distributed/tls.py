"""Mutual TLS 1.3 on the TCP channels between a run and its serves (docs/distributed.md,
"Security"): a deployment's certificate authority, made by `encdyn cert init DIR`, signs a
certificate for each serve (its host names and addresses) and each run (`encdyn cert issue
NAME`); a serve accepts only a peer with a certificate of that CA, a run only a serve whose
certificate of that CA names the address in the graph. Keys and certificates come from the
`cryptography` package, the handshake from Python's ssl (OpenSSL).

A party's files are one folder: DIR/NAME/ with cert.pem, key.pem (0600) and ca.pem, the CA's
certificate, so `--tls DIR/NAME` (or a graph's `"tls": "DIR/NAME"`) names all three."""

from __future__ import annotations

import datetime
import ipaddress
import os
import ssl
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from encdyn.atomic import write_new
from encdyn.errors import UserError, quoted

if TYPE_CHECKING:
    from cryptography import x509
    from cryptography.hazmat.primitives.asymmetric import ec

CA_CERT, CA_KEY = "ca.pem", "ca-key.pem"  # in the CA's folder
CERT, KEY = "cert.pem", "key.pem"  # in a party's folder, beside a copy of CA_CERT
DEFAULT_DAYS = 365
HANDSHAKE_TIMEOUT_S = 10.0  # a peer that connects and never completes a handshake is dropped


@dataclass(frozen=True)
class TlsFiles:
    cert: Path
    key: Path
    ca: Path

    @staticmethod
    def of(folder: Path) -> TlsFiles:
        return TlsFiles(folder / CERT, folder / KEY, folder / CA_CERT)

    def context(self, server: bool, where: str) -> ssl.SSLContext:
        """A TLS 1.3 context that presents this certificate and accepts only peers with one of
        this CA (a server requires the client's; a client checks the server's host name)."""
        ctx = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER if server else ssl.PROTOCOL_TLS_CLIENT)
        ctx.minimum_version = ssl.TLSVersion.TLSv1_3
        ctx.verify_mode = ssl.CERT_REQUIRED
        files = ((self.ca, "the CA's certificate"), (self.cert, "a certificate"), (self.key, "its key"))
        for path, what in files:
            if not path.is_file():
                raise UserError(f"{where}: {path} is not a file (expected {what}, PEM, as `encdyn cert "
                                "issue` writes it)")
        try:
            ctx.load_verify_locations(cafile=str(self.ca))
            ctx.load_cert_chain(str(self.cert), str(self.key))
        except (ssl.SSLError, OSError, ValueError) as exc:
            raise UserError(f"{where}: the certificate {self.cert}, key {self.key} or CA {self.ca} does not "
                            f"load: {getattr(exc, 'reason', None) or exc} (expected the PEM files of `encdyn "
                            "cert issue`)") from None
        return ctx


def tls_option(folder: Path | None, cert: Path | None, key: Path | None, ca: Path | None,
               where: str) -> TlsFiles | None:
    """`--tls DIR` or all of `--tls-cert/--tls-key/--tls-ca` (or none: no TLS)."""
    given = [p for p in (cert, key, ca) if p is not None]
    if folder is not None and given:
        raise UserError(f"{where}: --tls DIR and --tls-cert/--tls-key/--tls-ca together (expected one way)")
    if folder is not None:
        return TlsFiles.of(folder)
    if not given:
        return None
    if len(given) != 3:
        raise UserError(f"{where}: --tls-cert, --tls-key and --tls-ca go together (expected all three)")
    assert cert is not None and key is not None and ca is not None
    return TlsFiles(cert, key, ca)


def graph_tls(experiment: dict, base: Path) -> TlsFiles | None:
    """A graph's experiment.tls (a folder, or the three files), relative to the graph's folder."""
    given = experiment.get("tls")
    if given is None:
        return None
    if isinstance(given, str):
        return TlsFiles.of(base / given)
    return TlsFiles(base / given["cert"], base / given["key"], base / given["ca"])


def handshake_failure(exc: BaseException) -> str:
    """Why a TLS handshake failed, in a few words (OpenSSL's verify message or alert)."""
    if isinstance(exc, ssl.SSLCertVerificationError):
        return f"certificate verify failed: {exc.verify_message.rstrip('.')}"
    if isinstance(exc, ssl.SSLError):
        return str(exc.reason or exc).replace("_", " ").lower()
    return str(exc) or type(exc).__name__


# --- issuing: `encdyn cert`


def _name(common: str) -> x509.Name:
    from cryptography import x509
    from cryptography.x509.oid import NameOID

    return x509.Name([x509.NameAttribute(NameOID.COMMON_NAME, common)])


def _pem_key(key: ec.EllipticCurvePrivateKey) -> str:
    from cryptography.hazmat.primitives import serialization

    return key.private_bytes(serialization.Encoding.PEM, serialization.PrivateFormat.PKCS8,
                             serialization.NoEncryption()).decode()


def _pem_cert(cert: x509.Certificate) -> str:
    from cryptography.hazmat.primitives import serialization

    return cert.public_bytes(serialization.Encoding.PEM).decode()


def _new_key() -> ec.EllipticCurvePrivateKey:
    from cryptography.hazmat.primitives.asymmetric import ec

    return ec.generate_private_key(ec.SECP256R1())


def _free(paths: list[Path], what: str) -> None:
    for path in paths:
        if os.path.lexists(path):
            raise UserError(f"{what}: {path} exists (a key or certificate is never overwritten; expected a "
                            "new folder)")


def _write(files: dict[Path, tuple[str, int]], what: str) -> None:
    try:
        for path, (text, mode) in files.items():
            write_new(path, text, mode)
    except FileExistsError as exc:
        raise UserError(f"{what}: {exc.filename} appeared meanwhile; nothing was overwritten") from None


def init_ca(folder: Path, days: int = 10 * DEFAULT_DAYS) -> None:
    """A new CA in `folder` (created, or empty of CA files): its key (0600) and certificate."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes

    what = f"encdyn cert init {folder}"
    _free([folder / CA_CERT, folder / CA_KEY], what)
    folder.mkdir(parents=True, exist_ok=True)
    key = _new_key()
    now = datetime.datetime.now(datetime.UTC)
    name = _name(f"EncDyn CA {folder.resolve().name}")
    cert = (x509.CertificateBuilder().subject_name(name).issuer_name(name).public_key(key.public_key())
            .serial_number(x509.random_serial_number()).not_valid_before(now - datetime.timedelta(minutes=5))
            .not_valid_after(now + datetime.timedelta(days=days))
            .add_extension(x509.BasicConstraints(ca=True, path_length=0), critical=True)
            .add_extension(x509.KeyUsage(digital_signature=False, content_commitment=False,
                                         key_encipherment=False, data_encipherment=False, key_agreement=False,
                                         key_cert_sign=True, crl_sign=True, encipher_only=False,
                                         decipher_only=False), critical=True)
            .sign(key, hashes.SHA256()))
    _write({folder / CA_KEY: (_pem_key(key), 0o600), folder / CA_CERT: (_pem_cert(cert), 0o644)}, what)


def issue(ca: Path, name: str, hosts: list[str], days: int = DEFAULT_DAYS,
          starts: datetime.datetime | None = None) -> Path:
    """A certificate of the CA in `ca` for `name`, valid for `hosts` (DNS names or IP addresses:
    where a serve is reached; none for a run's), in the new folder ca/name; that folder."""
    from cryptography import x509
    from cryptography.hazmat.primitives import hashes, serialization
    from cryptography.x509.oid import ExtendedKeyUsageOID

    what = f"encdyn cert issue {name}"
    if not name or name in (".", "..") or "/" in name or "\0" in name:
        raise UserError(f"{what}: expected a name for a folder (no '/'), got {quoted(name)}")
    try:
        ca_key = serialization.load_pem_private_key((ca / CA_KEY).read_bytes(), None)
        ca_cert = x509.load_pem_x509_certificate((ca / CA_CERT).read_bytes())
    except (OSError, ValueError) as exc:
        raise UserError(f"{what}: --ca {ca}: no CA there ({getattr(exc, 'strerror', None) or exc}; expected "
                        "the folder of `encdyn cert init`)") from None
    sans: list[x509.GeneralName] = []
    for host in hosts:
        try:
            sans.append(x509.IPAddress(ipaddress.ip_address(host)))
        except ValueError:
            if not host or any(c.isspace() or c in "/:\0" for c in host):
                raise UserError(f"{what}: --host {quoted(host)}: expected a host name or an IP "
                                "address") from None
            sans.append(x509.DNSName(host))
    folder = ca / name
    _free([folder / CERT, folder / KEY, folder / CA_CERT], what)
    folder.mkdir(exist_ok=True)
    key = _new_key()
    start = starts or datetime.datetime.now(datetime.UTC) - datetime.timedelta(minutes=5)
    builder = (x509.CertificateBuilder().subject_name(_name(name)).issuer_name(ca_cert.subject)
               .public_key(key.public_key()).serial_number(x509.random_serial_number())
               .not_valid_before(start).not_valid_after(start + datetime.timedelta(days=days))
               .add_extension(x509.BasicConstraints(ca=False, path_length=None), critical=True)
               .add_extension(x509.ExtendedKeyUsage([ExtendedKeyUsageOID.SERVER_AUTH,
                                                     ExtendedKeyUsageOID.CLIENT_AUTH]), critical=False))
    if sans:
        builder = builder.add_extension(x509.SubjectAlternativeName(sans), critical=False)
    cert = builder.sign(ca_key, hashes.SHA256())
    _write({folder / KEY: (_pem_key(key), 0o600), folder / CERT: (_pem_cert(cert), 0o644),
            folder / CA_CERT: ((ca / CA_CERT).read_text(), 0o644)}, what)
    return folder
