"""Writes a copy of an ffdkit synthetic-boat project mapped by a similarity x -> s R x + t
(clouds as double PLY, truth, pairs; lambda scaled), for the README's invariance figures.

usage: python3 scripts/transform_project.py SRC DST SCALE TX,TY,TZ ANGLE
(R: rotation by ANGLE radians about (0.3, -0.5, 0.8)). Needs numpy.
"""
import sys, os, re, numpy as np, shutil
src, dst, scale = sys.argv[1], sys.argv[2], float(sys.argv[3])
t = np.array([float(v) for v in sys.argv[4].split(',')]); ang = float(sys.argv[5])
ax = np.array([0.3, -0.5, 0.8]); ax /= np.linalg.norm(ax)
K = np.array([[0,-ax[2],ax[1]],[ax[2],0,-ax[0]],[-ax[1],ax[0],0]])
R = np.eye(3) + np.sin(ang)*K + (1-np.cos(ang))*K@K
f = lambda X: (X @ R.T) * scale + t
def rply(p):
    d=open(p,'rb').read(); h=d.index(b'end_header\n')+11
    n=int(re.search(rb'element vertex (\d+)',d[:h]).group(1))
    return d[:h], np.frombuffer(d[h:h+n*24],dtype='<f8').reshape(n,3)
for sub in ['components','truth','pairs']: os.makedirs(os.path.join(dst,sub),exist_ok=True)
for sub in ['components','truth']:
    for fn in os.listdir(os.path.join(src,sub)):
        h,X=rply(os.path.join(src,sub,fn)); open(os.path.join(dst,sub,fn),'wb').write(h+f(X).astype('<f8').tobytes())
for fn in os.listdir(os.path.join(src,'pairs')):
    P=np.loadtxt(os.path.join(src,'pairs',fn),delimiter=',',skiprows=1,ndmin=2)
    Q=np.c_[f(P[:,:3]),f(P[:,3:])]
    np.savetxt(os.path.join(dst,'pairs',fn),Q,delimiter=',',header='ax,ay,az,bx,by,bz',comments='',fmt='%.17g')
toml=open(os.path.join(src,'project.toml')).read()
import re
m=re.search(r'^lambda = (\S+)$',toml,re.M)
if m:  # the project's own lambda, scaled
    toml=toml[:m.start()]+'lambda = %r' % (float(m.group(1))*scale)+toml[m.end():]
else:  # the default 0.5 m, scaled
    toml=toml.replace('# Synthetic boat','[parameters]\nlambda = %r\n\n# Synthetic boat' % (0.5*scale),1)
open(os.path.join(dst,'project.toml'),'w').write(toml)
